"""Bounded work through FMPy: every request beyond a limit of the core fails
initialization (or the step) with an exception and a logged message that names
the limit, within seconds, and the process lives on to run a good unit.

Each case runs `fmpy.simulate_fmu` with start values, as a user would; a
watchdog (pytest's own timeout is not installed) is the `timeout` of a thread.
"""

import os
import tempfile
import threading

import pytest
from fmpy import simulate_fmu

from conftest import COMMAND

# The limits the core states (src/command/impulses.rs, msic.rs, legs.rs,
# src/sim/simulation.rs, src/script/mod.rs).
MAX_IMPULSES = 4096
MAX_SCAN_POINTS = 4096
MAX_LEGS = 1000
MAX_RESPONSE_VALUES = 1 << 24
MAX_SCRIPT_BYTES = 1 << 20


def run(fmu_path, start_values, **kwargs):
    """simulate_fmu on a thread with a 60 s watchdog; returns (exception or None, log)."""
    log = []

    def logger(env, instance, status, category, message):
        log.append(message.decode(errors="replace"))

    outcome = {}

    def target():
        try:
            simulate_fmu(fmu_path, start_values=start_values, logger=logger, **kwargs)
            outcome["error"] = None
        except Exception as e:  # noqa: BLE001 - any failure is what we look for
            outcome["error"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(60)
    assert not t.is_alive(), f"{start_values} did not return within 60 s: the work is not bounded"
    return outcome["error"], "\n".join(log)


def fails_naming(fmu_path, start_values, words, **kwargs):
    error, log = run(fmu_path, start_values, stop_time=4.0, **kwargs)
    assert error is not None, f"{start_values} ran through"
    for w in words:
        assert w in log, f"{w!r} not in the log:\n{log}"


def script(text, name="m.rhai"):
    d = tempfile.mkdtemp(prefix="crane_limits_")
    path = os.path.join(d, name)
    with open(path, "w") as f:
        f.write(text)
    return path


@pytest.mark.parametrize("command,n_modes", [("zvdd", 12), ("zv", 16), ("zvd", 30), ("mzv", 30)])
def test_row1_shaper_impulses(fmu_path, command, n_modes):
    fails_naming(
        fmu_path,
        {"command": COMMAND[command], "n_modes": n_modes},
        [f"limit of {MAX_IMPULSES}", "shaper_modes"],
    )


@pytest.mark.parametrize("name,value", [("W", 5.6e-309), ("H", 1e160), ("a", 1e300), ("g", 1.7e308), ("m_c", 1.7e308)])
def test_row2_derived_quantities(fmu_path, name, value):
    fails_naming(fmu_path, {name: value}, ["(derived)", "too extreme"])


def test_row3_dtau_grid(fmu_path):
    fails_naming(fmu_path, {"dtau_grid": 1e-9}, ["dtau_grid", f"limit of {MAX_SCAN_POINTS} grid points"])


def test_row5_one_step_of_1e300_s_without_stop_time(fmu_path):
    # a held jib acceleration keeps the pendulum swinging: every step costs work
    start = {"command": COMMAND["external"], "u_acc_ext": 0.1}
    error, log = run(fmu_path, start, stop_time=1e300, output_interval=1e300, set_stop_time=False)
    assert error is not None
    # refused up front by the boundary's longest step, or by the integrator's step limit
    assert "limit" in log or "a step is at most 1000 s" in log, log


def test_row6_response_size_in_a_maneuver_script(fmu_path):
    path = script("simulate(crane(), msic(), #{ t_end: 1e9, dt_out: 1e-3 });\nmove_to(0.6, msic())")
    # the unit's engine is the maneuver subset: a script cannot ask it for a response at all
    fails_naming(fmu_path, {"maneuver": path}, ["Function not found: simulate"])


def test_row7_script_built_maneuver_of_100000_legs(fmu_path):
    path = script("let m = move_to(0.6, msic()); for i in 0..100000 { m = m + dwell(0.001); } m")
    fails_naming(fmu_path, {"maneuver": path}, [f"at most {MAX_LEGS} legs"])


def test_row8_maneuver_files(fmu_path):
    d = tempfile.mkdtemp(prefix="crane_limits_")
    fifo = os.path.join(d, "fifo")
    os.mkfifo(fifo)
    big = script("// " + "x" * MAX_SCRIPT_BYTES + "\nmove_to(0.6, msic())\n", "big.rhai")
    for path, word in [("/dev/zero", "character device"), (fifo, "FIFO"), (big, f"limit of {MAX_SCRIPT_BYTES} bytes")]:
        fails_naming(fmu_path, {"maneuver": path}, [word])
    error, _ = run(fmu_path, {"maneuver": "/dev/stdin"}, stop_time=4.0)
    assert error is not None


def test_the_process_lives_on_and_a_good_unit_runs(fmu_path):
    error, log = run(fmu_path, {}, stop_time=4.0)
    assert error is None, log

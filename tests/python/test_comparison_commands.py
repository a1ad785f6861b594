"""The comparison commands through FMPy: every new `command` value
designs, runs, ends at rest at x = d, and leaves a small fraction of TORB's
residual vibration.

Default plant (Table 1: h = 0.025, n_modes = 1, the nonlinear equations).
Every command here is designed to cancel the coupled modes of the linear
design model, so the residual `vib_amp` after the move is a small fraction of
the unshaped TORB move's, measured at the same time.
"""

import pytest
from conftest import COMMAND, simulate

NEW_COMMANDS = ["sine", "zvmm", "tozv", "zv", "zvd", "zvdd", "ei", "ei2", "mzv"]

# Commands without equal acceleration steps: the plan has dtau 0 and no amplitudes.
NO_STEPS = {"zvmm", "tozv", "zv", "zvd", "zvdd", "ei", "ei2", "mzv"}

# EI does not zero the designed mode: by design it leaves the residual ratio v_tol
# (default 0.05) there, which would sit right at the 5 % bound. A tighter tolerance makes
# the EI command cancel the mode to 1 % instead; the default v_tol is checked on its own
# below (`test_ei_leaves_v_tol_of_torb_s_residual`).
START = {"ei": {"v_tol": 0.01}}

D = 0.6  # Table 1's travel distance, the FMU's default `d`


def duration(fmu_path, start_values):
    """The command duration `T`, a calculated parameter known after initialization."""
    return simulate(fmu_path, start_values, stop_time=1e-3, output=["T"])["T"][-1]


def end_of_move(fmu_path, start_values, stop_time):
    res = simulate(fmu_path, start_values, stop_time=stop_time, output=["x", "v", "vib_amp", "T"])
    return res[-1]


def torb_vib_amp(fmu_path, stop_time, extra=None):
    start = {"command": COMMAND["torb"], **(extra or {})}
    return end_of_move(fmu_path, start, stop_time)["vib_amp"]


def test_the_enumeration_lists_every_command(model_description):
    kinds = {t.name: t for t in model_description.typeDefinitions}
    items = {i.name: int(i.value) for i in kinds["CommandKind"].items}
    assert items == COMMAND
    for i in kinds["CommandKind"].items:
        assert i.description, f"{i.name} has no description"


@pytest.mark.parametrize("name", NEW_COMMANDS)
def test_command_ends_at_rest_at_d_with_a_small_fraction_of_torb_s_residual(fmu_path, name):
    start = {"command": COMMAND[name], **START.get(name, {})}
    t_end = duration(fmu_path, start) + 1.0
    end = end_of_move(fmu_path, start, t_end)
    assert end["T"] > 0.0
    assert end["x"] == pytest.approx(D, abs=1e-9)
    assert end["v"] == pytest.approx(0.0, abs=1e-9)
    torb = torb_vib_amp(fmu_path, t_end)
    assert torb > 0.1, "TORB's move should leave a clear residual to compare with"
    assert end["vib_amp"] < 0.05 * torb, f"{name}: {end['vib_amp']} vs TORB's {torb}"


@pytest.mark.parametrize("name", NEW_COMMANDS)
def test_steps_and_amplitudes_of_each_command(fmu_path, name):
    res = simulate(fmu_path, {"command": COMMAND[name]}, stop_time=1e-3, output=["steps", "dtau_used", "A[1]"])[-1]
    if name in NO_STEPS:
        assert (res["steps"], res["dtau_used"], res["A[1]"]) == (0, 0.0, 0.0)
    else:
        # the sine command reports the 30-mode MSIC it is fitted to (sine_dtau = 0.03 s)
        assert res["steps"] == 2 * 30 + 3
        assert res["dtau_used"] == pytest.approx(0.03)
        assert res["A[1]"] != 0.0


@pytest.mark.parametrize("v_tol", [0.02, 0.05])
def test_ei_leaves_v_tol_of_torb_s_residual(fmu_path, v_tol):
    # At the design frequencies each coupled mode keeps v_tol of TORB's residual on the
    # linear model, the plant it is designed on. vib_amp sums amplitudes of the physical
    # coordinates (theta, q_1), each a mix of both modes, so its ratio is v_tol only up to
    # that mix: measured 1.24 v_tol here for v_tol from 0.01 to 0.1.
    linear = {"model": 2}
    start = {"command": COMMAND["ei"], "v_tol": v_tol, **linear}
    t_end = duration(fmu_path, start) + 1.0
    ratio = end_of_move(fmu_path, start, t_end)["vib_amp"] / torb_vib_amp(fmu_path, t_end, linear)
    assert 0.5 * v_tol < ratio < 1.5 * v_tol, ratio


@pytest.mark.parametrize("name", ["zvmm", "tozv", "zv", "zvd", "ei2", "mzv"])
def test_three_modes_all_cancelled_and_shaper_modes_limits_it(fmu_path, name):
    # n_modes = 3: four coupled modes; cancelling only the swing mode (shaper_modes = 1)
    # leaves the slosh residual, cancelling all of them (0) does not
    plant = {"n_modes": 3, "h": 0.05}
    runs = {}
    for modes in (0, 1):
        start = {"command": COMMAND[name], "shaper_modes": modes, **plant}
        t_end = duration(fmu_path, start) + 1.0
        end = end_of_move(fmu_path, start, t_end)
        assert end["x"] == pytest.approx(D, abs=1e-9)
        runs[modes] = end["vib_amp"] / torb_vib_amp(fmu_path, t_end, plant)
    assert runs[0] < 0.05, runs
    assert runs[1] > runs[0], runs


def test_shaper_modes_beyond_the_design_model_is_refused(make_unit):
    # one sloshing mode: two coupled modes, so 5 is more than the design model has
    u = make_unit()
    with pytest.raises(Exception):
        u.initialize(command=COMMAND["zv"], shaper_modes=5)
    assert "shaper_modes = 5" in u.log_text(), u.log_text()

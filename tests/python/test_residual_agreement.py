"""One residual, % of TORB's, in every interface (docs/MODEL.md §6): eq. 15 on the plant
state at the end T of the move over eq. 15 at the end of TORB's move (its own T). The
command line (`crane design`), rhai (`residual_percent`), the unit through FMPy (`vib_amp`
at each T) and the demo give the same number to the printed precision (4 decimals); and
a stop time before T is a warning naming T and the stop time."""

import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

from conftest import COMMAND, simulate

ROOT = pathlib.Path(__file__).resolve().parents[2]
CRANE = pathlib.Path(os.environ.get("CRANE_BIN", ROOT / "target" / "release" / "crane"))


@pytest.fixture(scope="module")
def crane_bin():
    if not CRANE.is_file():
        pytest.fail(f"{CRANE} does not exist: build it with `cargo build --release --bin crane`")
    return str(CRANE)


def fmu_residual_at_t(fmu_path, values):
    """vib_amp at the end T of the move, the run stopped exactly there."""
    t = simulate(fmu_path, values, stop_time=0.01, output=["T"])[-1]["T"]
    return simulate(fmu_path, values, stop_time=float(t), output=["vib_amp"])[-1]["vib_amp"]


CASES = [({}, []), ({"h": 0.05, "n_modes": 3}, ["--h", "0.05", "--n-modes", "3"]),
         ({"command": COMMAND["zvd"]}, ["--command", "zvd"])]


@pytest.mark.parametrize("values,args", CASES)
def test_cli_rhai_and_fmu_give_one_residual_percent(fmu_path, crane_bin, tmp_path, values, args):
    cli = json.loads(subprocess.run([crane_bin, "design", "--json", *args], capture_output=True, text=True,
                                    check=True).stdout)["residual_percent_of_torb"]
    crane = ", ".join(f"{k}: {v}" for k, v in values.items() if k != "command")
    command = {v: k for k, v in COMMAND.items()}[values.get("command", COMMAND["msic"])]
    script = tmp_path / "r.rhai"
    script.write_text(f"print(simulate(crane(#{{ {crane} }}), {command}()).residual_percent);\n")
    done = subprocess.run([crane_bin, "run", str(script), "--out", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rhai = float(done.stdout.strip().splitlines()[-1])
    fmu = 100 * fmu_residual_at_t(fmu_path, values) / fmu_residual_at_t(fmu_path, {**values, "command": COMMAND["torb"]})
    assert f"{rhai:.4f}" == f"{cli:.4f}", (rhai, cli)
    assert f"{fmu:.4f}" == f"{cli:.4f}", (fmu, cli)
    # MODEL.md §4: the negated deceleration leaves ~0.1 % of TORB's on the nonlinear plant
    assert cli < 1.0


def test_the_demo_prints_the_same_residual_as_crane_design(fmu_path, crane_bin):
    cli = json.loads(subprocess.run([crane_bin, "design", "--json"], capture_output=True, text=True,
                                    check=True).stdout)["residual_percent_of_torb"]
    demo = subprocess.run([sys.executable, str(ROOT / "tools" / "demo.py"), fmu_path],
                          capture_output=True, text=True, check=True).stdout
    got = re.search(r"residual vibration ([0-9.]+) % of TORB's", demo).group(1)
    assert got == f"{cli:.4f}", demo


def test_a_stop_time_before_the_move_s_end_is_a_warning(make_unit):
    u = make_unit()
    u.fmu.setupExperiment(startTime=0.0, stopTime=1.5)
    u.fmu.enterInitializationMode()
    u.fmu.exitInitializationMode()
    t = u.get("T")
    warnings = [m for s, c, m in u.messages if c == "logStatusWarning" and s == 1]
    assert len(warnings) == 1, u.messages
    assert "stop time 1.5 s" in warnings[0] and f"T = {t:g}"[:7] in warnings[0], warnings[0]

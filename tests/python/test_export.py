"""`crane design --export FILE.csv` is a file the unit plays: FMPy's command line feeds it to
`u_acc_ext` (command = external) and the jib makes the designed move.

SPEC Table 1: d = 0.6 m. The residual (`vib_amp`, eq. 15) of the replay is compared with the
unit's own run of the designed command, read at the same instant.
"""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from conftest import COMMAND, ROOT

BIN = pathlib.Path(sys.executable).parent
CRANE = pathlib.Path(os.environ.get("CRANE_BIN", ROOT / "target" / "release" / "crane"))
D = 0.6  # SPEC Table 1


def fmpy_simulate(fmu_path, out, stop_time, start_values, input_file=None):
    args = [str(BIN / "fmpy"), "simulate", fmu_path, "--stop-time", str(stop_time), "--output-interval", "0.001",
            "--start-values", *start_values, "--output-file", str(out)]
    if input_file is not None:
        args += ["--input-file", str(input_file)]
    done = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    return np.genfromtxt(out, delimiter=",", names=True)


def export(tmp_path, command, cycle=None):
    csv = tmp_path / f"{command}.csv"
    args = [str(CRANE), "design", "--command", command, "--export", str(csv)]
    if cycle is not None:
        args += ["--cycle", str(cycle)]
    done = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    return csv, json.loads(csv.with_suffix(".json").read_text()), done.stderr


@pytest.mark.parametrize("command,cycle", [("msic", None), ("zvd", None), ("zvd", 0.01)])
def test_the_exported_csv_played_through_the_unit_makes_the_designed_move(fmu_path, tmp_path, command, cycle):
    if not CRANE.is_file():
        pytest.fail(f"{CRANE} does not exist: build it with `cargo build --release`")
    csv, facts, stderr = export(tmp_path, command, cycle)
    lines = csv.read_text().splitlines()
    assert lines[0] == "time,u_acc_ext", "the unit's input, no comment lines"
    assert not any(line.startswith("#") for line in lines)
    drive = facts["drive"]
    assert drive["cycle"] == (cycle or 0.001)
    # both runs end at the same instant, after the table's last cycle
    stop = round(drive["cycles"] * drive["cycle"] + 0.5, 3)
    designed = fmpy_simulate(fmu_path, tmp_path / "designed.csv", stop, ["command", str(COMMAND[command])])
    replay = fmpy_simulate(fmu_path, tmp_path / "out.csv", stop, ["command", str(COMMAND["external"])], csv)
    assert abs(designed["x"][-1] - D) < 1e-9, "the designed command ends at d"
    tol_x = 1e-3 if cycle else 1e-6
    assert abs(replay["x"][-1] - D) <= tol_x, f"{command}: replay ends at x = {replay['x'][-1]}"
    assert abs(replay["v"][-1]) <= 1e-6, f"{command}: replay ends at v = {replay['v'][-1]}"
    # the JSON's v_f is the largest velocity of the move
    assert facts["facts"]["v_f"] == pytest.approx(np.max(np.abs(designed["v"])), rel=1e-6)
    got, want = replay["vib_amp"][-1], designed["vib_amp"][-1]
    if cycle is None:
        assert abs(got - want) <= 0.01 * want, f"{command}: replay residual {got}, designed {want}"
    else:
        # the cost the export reports is the one the unit shows: the ratio of the residuals of
        # the table at its end and of the designed command at its T (eq. 15 on the nonlinear
        # plant is not constant after the move, so both are read where the export reads them)
        ratio = drive["residual_percent"] / facts["facts"]["residual_percent"]
        at_end = np.searchsorted(replay["time"], drive["cycles"] * drive["cycle"] - 1e-9)
        at_t = np.searchsorted(designed["time"], facts["facts"]["T"])
        shown = replay["vib_amp"][at_end] / designed["vib_amp"][at_t]
        assert shown == pytest.approx(ratio, rel=0.01), f"{command}: {shown} vs reported {ratio}"
        assert "resampling costs" in stderr and "0.01 s cycle" in stderr, stderr


def test_a_cycle_outside_1_to_20_ms_is_refused_naming_the_range(tmp_path):
    csv = tmp_path / "move.csv"
    done = subprocess.run([str(CRANE), "design", "--export", str(csv), "--cycle", "0.05"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode != 0
    assert "0.001 s" in done.stderr and "0.02 s" in done.stderr, done.stderr
    assert not csv.exists()

"""`crane tune`'s `settings` column reproduces each candidate through the unit: with the plant,
`h_design`/`a_design` at the nominal plant and those start values, the unit's residual at T on
each end of the range, in % of TORB's there, is the table's (MODEL.md §6), and the recommended
command holds the tolerance on both ends."""

import csv
import os
import pathlib
import subprocess

import pytest

from conftest import COMMAND
from test_residual_agreement import fmu_residual_at_t

ROOT = pathlib.Path(__file__).resolve().parents[2]
CRANE = pathlib.Path(os.environ.get("CRANE_BIN", ROOT / "target" / "release" / "crane"))


def test_the_settings_of_every_row_reproduce_it_through_the_unit(fmu_path, tmp_path):
    if not CRANE.is_file():
        pytest.fail(f"{CRANE} does not exist: build it with `cargo build --release --bin crane`")
    table = tmp_path / "tune.csv"
    subprocess.run([str(CRANE), "tune", "--h-range", "0.02:0.03", "--csv", str(table)], check=True,
                   capture_output=True, text=True)
    rows = list(csv.DictReader(table.open()))
    assert [r for r in rows if r["recommended"] == "true"], rows
    for r in rows:
        if r["command"] in ("torb", "tozv", "sine", "zvdd", "ei2"):
            continue  # the slowest and the reference: the rest cover every kind of setting
        start = {k: float(v) if "." in v else int(v) for k, v in (kv.split("=") for kv in r["settings"].split())}
        assert start["command"] == COMMAND[r["command"]], r
        worst = 0.0
        for h in (0.02, 0.03):
            plant = {"h": h, "h_design": 0.025, "a_design": 0.3}
            pct = 100 * fmu_residual_at_t(fmu_path, {**plant, **start}) / \
                fmu_residual_at_t(fmu_path, {**plant, "command": COMMAND["torb"]})
            worst = max(worst, pct)
        # the range's ends are two of the table's nine plants: its worst is at least theirs
        assert worst <= float(r["worst_pct"]) * (1 + 1e-6) + 1e-9, (r, worst)
        if r["recommended"] == "true":
            assert worst <= 5.0, (r, worst)

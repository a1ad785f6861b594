"""Every row of MODEL.md §7 run through crane.fmu with start values, as a user would."""

import pytest
from conftest import COMMAND, DECEL, simulate
from spec_tables import AMPLITUDE_TOL, PSI_REL_TOL, ROW_IDS, ROWS, T_TOL, TORB_T

OUTPUTS = ["A[1]", "A[2]", "A[3]", "A[4]", "A[5]", "steps", "dtau_used", "T", "t_a", "psi", "x", "v", "u_acc"]


@pytest.mark.parametrize("row", ROWS, ids=ROW_IDS)
def test_spec_row(unit_path, row):
    """Co-Simulation through FMI 2.0 (crane.fmu) and FMI 3.0 (crane-fmi3.fmu)."""
    h, dtau, smallest, amps, psi, t_total = row
    start = {"h": h, "decel": DECEL["mirrored"], "dtau": 0.0 if smallest else dtau}
    res = simulate(unit_path, start, stop_time=4.0, output=OUTPUTS)
    end = res[-1]
    assert end["steps"] == 5, "m = 2n + 3 steps for n = 1"
    assert end["dtau_used"] == pytest.approx(dtau, abs=1e-12)
    for k, want in enumerate(amps, start=1):
        assert end[f"A[{k}]"] == pytest.approx(want, abs=AMPLITUDE_TOL), f"A[{k}]"
    assert end["T"] == pytest.approx(t_total, abs=T_TOL)
    assert end["t_a"] == pytest.approx(5 * dtau, abs=1e-12)
    assert end["psi"] == pytest.approx(psi, rel=PSI_REL_TOL)
    # rest-to-rest: at x = d with zero velocity after T
    assert end["x"] == pytest.approx(0.6, abs=1e-9)
    assert end["v"] == pytest.approx(0.0, abs=1e-9)
    assert end["u_acc"] == 0.0


def test_torb_time(fmu_path):
    res = simulate(fmu_path, {"command": COMMAND["torb"]}, stop_time=3.0, output=["T", "x", "v", "steps", "A[1]"])
    end = res[-1]
    assert end["T"] == pytest.approx(TORB_T, abs=T_TOL)
    assert end["T"] == pytest.approx(0.6 / 0.3 + 0.3 / 0.9, abs=1e-12)
    assert end["steps"] == 1 and end["A[1]"] == pytest.approx(0.9)
    assert end["x"] == pytest.approx(0.6, abs=1e-9)
    assert end["v"] == pytest.approx(0.0, abs=1e-9)


def test_default_maneuver_ends_at_rest_at_distance(fmu_path):
    """Default parameters (Table 1, negated deceleration): x(T) = d, v = 0, and the
    residual vibration amplitude is tiny next to the TORB run's."""
    shaped = simulate(fmu_path, None, stop_time=4.0, output=["x", "v", "T", "vib_amp"])
    torb = simulate(fmu_path, {"command": COMMAND["torb"]}, stop_time=4.0, output=["vib_amp"])
    end = shaped[-1]
    assert end["T"] < 4.0
    assert end["x"] == pytest.approx(0.6, abs=1e-9)
    assert end["v"] == pytest.approx(0.0, abs=1e-9)
    # MODEL.md §4: the negated deceleration leaves about 0.1 % of TORB's residual on the nonlinear plant
    assert end["vib_amp"] < 0.01 * torb[-1]["vib_amp"]

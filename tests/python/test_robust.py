"""The robust spill-limited command through FMPy: `command = robust`
designs by its cone program at initialization, runs, ends at rest at x = d,
and stays vibration-free on a plant whose depth is 20 % below the modelled
one, where the MSIC of the same stage length does not.
"""

import pytest
from conftest import COMMAND, simulate

D = 0.6  # Table 1's travel distance
H_MODELLED = 0.025  # Table 1's liquid level
T_A = 1.95  # the stage length of the prototype's figures (MSIC: 5 steps of 0.39 s)


def end_of(start, stop_time):
    res = simulate(pytest.fmu_path, start, stop_time=stop_time,
                   output=["x", "v", "vib_amp", "T", "t_a", "robust_worst", "steps", "dtau_used"])
    return res[-1]


@pytest.fixture(autouse=True)
def _path(fmu_path):
    pytest.fmu_path = fmu_path


def test_robust_ends_at_rest_at_d():
    end = end_of({"command": COMMAND["robust"]}, stop_time=5.0)
    assert end["x"] == pytest.approx(D, abs=1e-9)
    assert end["v"] == pytest.approx(0.0, abs=1e-9)
    # T = t_a + d/v_f for a stage and its negated deceleration
    assert end["T"] == pytest.approx(end["t_a"] + D / 0.3, abs=1e-9)
    # the fastest stage on the 0.01 s grid whose worst case over h(1 ± 0.3) is within 5 %
    assert end["dtau_used"] == pytest.approx(0.01, abs=1e-12)
    assert end["steps"] == round(end["t_a"] / 0.01)
    assert 0.0 < end["robust_worst"] <= 5.0
    torb = end_of({"command": COMMAND["torb"]}, stop_time=5.0)["vib_amp"]
    assert end["vib_amp"] < 0.05 * torb


def test_robust_stays_quiet_when_the_depth_is_20_percent_off():
    actual = {"h": 0.8 * H_MODELLED, "h_design": H_MODELLED}
    stop = T_A + D / 0.3 + 0.5
    torb = end_of({"command": COMMAND["torb"], **actual}, stop)["vib_amp"]
    robust = end_of({"command": COMMAND["robust"], "t_a_target": T_A, **actual}, stop)
    msic = end_of({"command": COMMAND["msic"], "dtau": T_A / 5, **actual}, stop)
    assert robust["t_a"] == pytest.approx(T_A, abs=1e-9)
    assert robust["vib_amp"] < 0.05 * torb, "the robust command keeps the 5 % band at h_a/h_m = 0.8"
    assert msic["vib_amp"] > 0.05 * torb, "the MSIC of the same length does not"


def test_spill_limit_and_range_parameters_exist_with_units(model_description):
    v = {x.name: x for x in model_description.modelVariables}
    assert v["spill_max"].unit == "m" and v["t_a_target"].unit == "s"
    for name in ["robust_h", "robust_a", "robust_samples", "robust_tol"]:
        assert v[name].causality == "parameter" and v[name].description

"""Short moves through FMPy: the packaged unit designs a 1 mm and a 5 cm move with
the MSIC, TORB, ZVD and the robust command, ends at rest at x = d, and never drives the
jib backwards or above v_max (checked on the 1 ms output grid; the Rust tests check the
closed-form command at every breakpoint)."""

import math

import pytest
from conftest import COMMAND, simulate

V_MAX, A_MAX = 0.3, 0.9  # Table 1


@pytest.fixture(autouse=True)
def _path(fmu_path):
    pytest.fmu_path = fmu_path


@pytest.mark.parametrize("name", ["msic", "torb", "zvd", "robust"])
@pytest.mark.parametrize("d", [0.001, 0.05])
def test_a_short_move_ends_at_rest_at_d_within_the_speed_limit(name, d):
    res = simulate(pytest.fmu_path, {"command": COMMAND[name], "d": d}, stop_time=4.0,
                   output=["x", "v", "T"])
    end = res[-1]
    assert end["x"] == pytest.approx(d, abs=1e-9)
    assert end["v"] == pytest.approx(0.0, abs=1e-12)
    assert res["v"].min() >= -1e-12 and res["v"].max() <= V_MAX + 1e-12
    assert end["T"] <= 4.0
    if name == "torb":
        # below v_max²/a_max = 0.1 m TORB is the triangular bang–bang
        assert end["T"] == pytest.approx(2 * math.sqrt(d / A_MAX), abs=1e-12)

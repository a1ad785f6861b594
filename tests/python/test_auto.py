"""`command = auto` through FMPy: at initialization the unit designs every other command,
measures each on the plants robust_h/robust_a span (robust_samples per range, linear model)
and runs the fastest whose worst residual is within robust_tol; `command_used` names it and
`robust_worst` is its worst case.

Checked from outside: the choice is the command itself (the same T and trajectory when that
command is set directly); its worst case, re-measured by simulating the unit's linear model
on every sampled plant against TORB on the same plant, is `robust_worst` and within the
tolerance; with a tolerance of TORB's own residual on the nominal plant the choice is TORB,
the time-optimal rigid-body move (T = d/v_max + v_max/a_max).
"""

import pytest
from conftest import COMMAND, MODEL, simulate

H = 0.025  # Table 1's liquid level
D, V_MAX, A_MAX = 0.6, 0.3, 0.9  # Table 1's move and limits
DESIGNED = {k: v for k, v in COMMAND.items() if k not in ("external", "target", "joystick", "auto")}


def initialized(make_unit, **start):
    u = make_unit()
    u.initialize(**start)
    return u


def end_of(make_unit, **start):
    """Steps the unit to the end of its command; returns (T, vib_amp there, the unit)."""
    u = initialized(make_unit, **start)
    t_end = u.get("T")
    u.step_to(t_end, h=t_end / 1000)
    return t_end, u.get("vib_amp"), u


def test_auto_runs_the_command_it_names(make_unit):
    start = {"command": COMMAND["auto"], "robust_h": 0.2}
    u = initialized(make_unit, **start)
    used = u.get("command_used")
    assert used in DESIGNED.values()
    assert 0.0 < u.get("robust_worst") <= 5.0
    direct = initialized(make_unit, **{**start, "command": used})
    assert direct.get("command_used") == used
    assert direct.get("T") == u.get("T")
    assert direct.get("t_a") == u.get("t_a")
    cols = ["x", "v", "theta", "delta"]
    a = simulate(pytest.fmu_path, start, stop_time=4.0, output=cols)
    b = simulate(pytest.fmu_path, {**start, "command": used}, stop_time=4.0, output=cols)
    for c in cols:
        assert (a[c] == b[c]).all(), c


@pytest.mark.parametrize("robust_h, robust_a, tol", [(0.2, 0.0, 0.05), (0.1, 0.05, 0.1)])
def test_the_choice_holds_the_tolerance_on_every_sampled_plant(make_unit, robust_h, robust_a, tol):
    samples = 3
    start = {"command": COMMAND["auto"], "robust_h": robust_h, "robust_a": robust_a,
             "robust_samples": samples, "robust_tol": tol}
    u = initialized(make_unit, **start)
    used, worst = u.get("command_used"), u.get("robust_worst")
    a_nominal = u.get("a")
    worst_seen = 0.0
    for i in range(samples):
        for j in range(samples if robust_a > 0 else 1):
            h = H * (1 - robust_h + 2 * robust_h * i / (samples - 1))
            a = a_nominal * (1 - robust_a + 2 * robust_a * j / (samples - 1)) if robust_a > 0 else a_nominal
            plant = {"h": h, "a": a, "h_design": H, "a_design": a_nominal, "model": MODEL["linear"]}
            _, residual, _ = end_of(make_unit, command=used, robust_h=robust_h, robust_a=robust_a,
                                    robust_samples=samples, robust_tol=tol, **plant)
            _, torb, _ = end_of(make_unit, command=COMMAND["torb"], **plant)
            worst_seen = max(worst_seen, 100 * residual / torb)
    assert worst_seen <= 100 * tol * (1 + 1e-6)
    assert worst_seen == pytest.approx(worst, rel=1e-6)


def test_a_tolerance_of_torbs_own_residual_chooses_torb(make_unit):
    u = initialized(make_unit, command=COMMAND["auto"], robust_h=0.0, robust_a=0.0, robust_tol=1.0)
    assert u.get("command_used") == COMMAND["torb"]
    assert u.get("T") == pytest.approx(D / V_MAX + V_MAX / A_MAX, abs=1e-12)
    assert u.get("robust_worst") == pytest.approx(100.0, abs=1e-9)


def test_command_used_is_the_command_for_every_other_command(make_unit):
    for name in ["torb", "msic", "zv", "robust"]:
        u = initialized(make_unit, command=COMMAND[name])
        assert u.get("command_used") == COMMAND[name], name
    u = initialized(make_unit, command=COMMAND["external"])
    assert u.get("command_used") == COMMAND["external"]


def test_auto_refuses_what_it_would_not_use(make_unit):
    for setting, value in [("spill_max", 0.01), ("t_a_target", 2.0)]:
        u = make_unit()
        u.fmu.setupExperiment(startTime=0.0)
        u.set(command=COMMAND["auto"], **{setting: value})
        u.fmu.enterInitializationMode()
        with pytest.raises(Exception):
            u.fmu.exitInitializationMode()
        assert setting in u.log_text() and "auto" in u.log_text()


def test_command_used_is_declared_as_a_calculated_enumeration(model_description):
    v = {x.name: x for x in model_description.modelVariables}["command_used"]
    assert v.causality == "calculatedParameter" and v.type == "Enumeration"
    assert v.declaredType.name == "CommandKind" and v.valueReference == 280
    items = {i.name: int(i.value) for i in v.declaredType.items}
    assert items == COMMAND


@pytest.fixture(autouse=True)
def _path(fmu_path):
    pytest.fmu_path = fmu_path

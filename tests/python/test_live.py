"""The live commands through the packaged unit, driven call by call (FMPy's FMU2Slave).

`command = target`: x_target changes at communication points, the unit re-plans from its
own state; every move must end at rest at its target (|x - target| < 1e-6 m, |v| < 1e-9 m/s)
with a residual (eq. 15, mean over a window after the arrival: the nonlinear plant trades
energy between its modes at rest, so an instant's value beats) under 1 % of TORB's for the
same displacement on the same plant (TORB run through the unit, command = torb), within
|u_acc| <= a_max and |v| <= v_max at every communication point.

`command = joystick`: after the demand is released the residual is the shaper's own at the
design frequency (0 for ZV, ZVD: the linear plant ends at rest to the integrator).

Two instances in one master loop: A (target) is the controller, B (external) the plant,
B.u_acc_ext <- A.u_acc before each of B's steps.
"""

import math
import random

import pytest
from conftest import COMMAND, MODEL, ROOT

TARGET, JOYSTICK = 14, 15
H = 1e-3
A_MAX, V_MAX = 0.9, 0.3  # Table 1 (SPEC.md)
SHAPER = {"zv": 1, "zvd": 2, "zvdd": 3, "ei": 4, "ei2": 5, "mzv": 6}


def mean(xs):
    return sum(xs) / len(xs)


def do_step(unit, t, h):
    """fmi2DoStep, returning its status (FMU2Slave.doStep raises on an error, returns nothing)."""
    return unit.fmu.fmi2DoStep(unit.fmu.component, t, h, 1)


class Run:
    """A stepped instance: its x_target / v_demand schedule applied at the communication
    points, every point's outputs recorded."""

    def __init__(self, unit, **start_values):
        self.u = unit
        unit.initialize(**start_values)
        self.rows = []
        self.statuses = []
        self.record()

    def record(self):
        g = self.u.get
        self.rows.append((self.u.time, g("x"), g("v"), g("u_acc"), g("vib_amp")))

    def run(self, schedule, t_end, name="x_target"):
        """`schedule`: [(t, value)], each value set at the first point at or after t."""
        pending = list(schedule)
        k = round(self.u.time / H)
        while self.u.time < t_end - 1e-12:
            while pending and pending[0][0] <= self.u.time + 1e-12:
                self.u.set(**{name: pending.pop(0)[1]})
            t = self.u.time
            self.statuses.append(do_step(self.u, t, H))
            k += 1
            self.u.time = k * H
            self.record()

    def window(self, t_from, t_to):
        return [r for r in self.rows if t_from - 1e-9 <= r[0] <= t_to + 1e-9]

    def check_limits(self):
        for t, _, v, a, _ in self.rows:
            assert abs(a) <= A_MAX * (1 + 1e-9), f"|u_acc| = {a} at t = {t}"
            assert abs(v) <= V_MAX * (1 + 1e-9), f"|v| = {v} at t = {t}"


def torb_residual(make_unit, d, window, **plant):
    """TORB's mean residual over `window` after its move of |d| from rest, on the plant `plant`."""
    u = make_unit("torb")
    r = Run(u, command=COMMAND["torb"], d=abs(d), **plant)
    T = u.get("T")
    r.run([], T + window)
    return mean([row[4] for row in r.window(T, T + window)])


def check_rest(make_unit, r, target, arrival, fraction, window=8.0, **plant):
    t, x, v, a, _ = r.rows[-1]
    assert abs(x - target) < 1e-6, f"x = {x}, target {target}"
    assert abs(v) < 1e-9, f"v = {v}"
    assert a == 0.0
    assert t >= arrival + window - 1e-9
    residual = mean([row[4] for row in r.window(arrival, arrival + window)])
    reference = torb_residual(make_unit, target - 0.0, window, **plant)
    print(f"residual {residual:.3e}, TORB's {reference:.3e}: {100 * residual / reference:.3f} %")
    assert residual < fraction * reference, f"residual {residual:e}, TORB's {reference:e}"
    r.check_limits()
    return residual / reference


def target_run(make_unit, schedule, t_end, **start_values):
    u = make_unit("target")
    sv = {"command": TARGET, "robust_h": 0.0, "x_target": schedule[0][1]}
    sv.update(start_values)
    r = Run(u, **sv)
    r.run(schedule[1:], t_end)
    return u, r


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_a_reversal_in_mid_move_ends_at_rest(make_unit, model):
    schedule = [(0.0, 0.8), (1.2, -0.2)]
    u, r = target_run(make_unit, schedule, 16.0, model=MODEL[model])
    assert u.get("replans") == 2
    assert r.window(1.2, 1.2)[0][2] > 0.1, "moving forward when reversed"
    arrival = u.get("t_arrival")
    assert 1.2 < arrival < 8.0
    assert not u.get("moving") and u.get("x_target_used") == -0.2
    fraction = 1e-4 if model == "linear" else 0.01
    check_rest(make_unit, r, -0.2, arrival, fraction, model=MODEL[model])


def arrivals(u, r, schedule, t_end):
    """Runs `schedule` (its first entry set at initialization), returning the planned
    arrival in force just before each change."""
    out = [u.get("t_arrival")]
    for t, x in schedule[1:]:
        r.run([], t)
        out.append(u.get("t_arrival"))
        u.set(x_target=x)
    r.run([], t_end)
    return out


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_a_target_changed_in_mid_move_ends_at_rest(make_unit, model):
    schedule = [(0.0, 0.3), (0.8, 0.6)]
    u = make_unit("target")
    r = Run(u, command=TARGET, robust_h=0.0, x_target=0.3, model=MODEL[model])
    before = arrivals(u, r, schedule, 16.0)
    assert before[1] > 0.8, f"the first plan arrives at {before[1]} s: the change is mid-move"
    assert u.get("replans") == 2
    fraction = 1e-4 if model == "linear" else 0.01
    check_rest(make_unit, r, 0.6, u.get("t_arrival"), fraction, model=MODEL[model])


@pytest.mark.parametrize(
    "model, interval, fraction",
    [
        ("linear", 0.0, 1e-4),
        ("nonlinear", 1.0, 0.01),
        # without corrections the time-optimal plans swing the load to 7 degrees and the
        # nonlinear plant, drifting from the linear design model, keeps 1.4 % of TORB's (a
        # single 1.2 m plan from rest keeps 1.1 %, the linear plant 1e-13 %): the corrections
        # every replan_interval (default 1 s) re-plan from the drifted state, to 0.2 %
        ("nonlinear", 0.0, 0.02),
    ],
)
def test_a_target_changed_twice_in_mid_move(make_unit, model, interval, fraction):
    # 0.6 m, then 0.3 m at 1 s, then 1.2 m at 2 s
    schedule = [(0.0, 0.6), (1.0, 0.3), (2.0, 1.2)]
    u = make_unit("target")
    r = Run(u, command=TARGET, robust_h=0.0, x_target=0.6, model=MODEL[model], replan_interval=interval)
    before = arrivals(u, r, schedule, 18.0)
    assert before[1] > 1.0 and before[2] > 2.0, before
    assert u.get("replans") == 3
    check_rest(make_unit, r, 1.2, u.get("t_arrival"), fraction, model=MODEL[model])


def test_a_1_mm_move_and_a_target_at_the_position_at_rest(make_unit):
    # the jib at rest at 0: x_target = 0 keeps it there; then a move of 1 mm
    u, r = target_run(make_unit, [(0.0, 0.0), (0.5, 0.001)], 12.0)
    assert u.get("replans") == 2
    assert all(row[3] == 0.0 and row[1] == 0.0 for row in r.window(0.0, 0.5)), "stays at rest"
    check_rest(make_unit, r, 0.001, u.get("t_arrival"), 0.01)
    # setting the target it is at, at rest, plans nothing more (the plan of 0 steps)
    u.set(x_target=0.001 + 0.0)
    assert u.get("replans") == 2


def test_fifty_random_targets_at_random_times(make_unit):
    rng = random.Random(17)
    t, schedule = 0.0, [(0.0, 0.4)]
    for _ in range(49):
        t += rng.uniform(0.05, 0.6)
        schedule.append((round(t / H) * H, rng.uniform(-1.0, 1.0)))
    t_last = schedule[-1][0]
    u, r = target_run(make_unit, schedule, t_last + 16.0, model=MODEL["linear"])
    assert u.get("replans") == 50
    assert [s for s in r.statuses if s != 0] == []
    target = schedule[-1][1]
    check_rest(make_unit, r, target, u.get("t_arrival"), 1e-4, model=MODEL["linear"])


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_a_target_changed_at_every_step_ends_at_rest_at_the_last(make_unit, model):
    # an operator dragging the drop point: x_target moves by 1 mm at each of 300 steps
    # (0.3 s), each re-plan replacing the last, then stays
    schedule = [(k * H, 0.4 + 0.001 * k) for k in range(300)]
    u, r = target_run(make_unit, schedule, 0.3 + 14.0, model=MODEL[model])
    assert u.get("replans") == 300
    assert [s for s in r.statuses if s != 0] == []
    fraction = 1e-4 if model == "linear" else 0.01
    check_rest(make_unit, r, schedule[-1][1], u.get("t_arrival"), fraction, model=MODEL[model])


def test_an_infeasible_target_keeps_the_plan_warns_and_goes_on(make_unit):
    u, r = target_run(make_unit, [(0.0, 0.6), (1.0, 1e6)], 14.0)
    # the step at t = 1 re-planned and failed: fmi2Warning (1), the others OK
    assert r.statuses[1000] == 1 and sum(r.statuses) == 1, [i for i, s in enumerate(r.statuses) if s]
    warnings = [m for s, c, m in u.messages if c == "logStatusWarning"]
    assert len(warnings) == 1 and "x_target = 1000000" in warnings[0] and "grid steps" in warnings[0], warnings
    assert "x_target_used = 0.6" in warnings[0]
    assert u.get("replans") == 1 and u.get("x_target_used") == 0.6
    check_rest(make_unit, r, 0.6, u.get("t_arrival"), 0.01)


def test_a_non_finite_target_is_an_error_naming_what_is_allowed(make_unit):
    u = make_unit()
    Run(u, command=TARGET, robust_h=0.0)
    with pytest.raises(Exception):
        u.set(x_target=math.nan)
    assert any("x_target" in m and "finite" in m for _, _, m in u.messages), u.log_text()


def test_model_exchange_refuses_the_live_commands(fmu_path):
    from fmpy import simulate_fmu

    for command, name in ((TARGET, "target"), (JOYSTICK, "joystick")):
        messages = []

        def logger(component, instance, status, category, message):
            messages.append(message.decode())

        with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
            simulate_fmu(
                fmu_path,
                fmi_type="ModelExchange",
                start_values={"command": command},
                stop_time=0.1,
                logger=logger,
            )
        assert any(f"command = {name}" in m and "need Co-Simulation" in m for m in messages), messages


def test_fmu_states_carry_the_plan_bit_for_bit(make_unit):
    u, r = target_run(make_unit, [(0.0, 0.6)], 0.7)
    u.set(x_target=0.2)
    state = u.fmu.getFMUstate()
    blob = u.fmu.serializeFMUstate(state)
    r.run([], 3.0)
    after = r.rows[-1]
    restored = u.fmu.deSerializeFMUstate(blob)
    u.fmu.setFMUstate(restored)
    u.time = 0.7
    r2 = Run.__new__(Run)
    r2.u, r2.rows, r2.statuses = u, [], []
    r2.run([], 3.0)
    assert r2.rows[-1] == after
    assert u.get("replans") == 2


@pytest.mark.parametrize("shaper", ["zv", "zvd", "zvdd", "mzv"])
def test_joystick_after_release_keeps_the_shapers_residual(make_unit, shaper):
    # linear plant, the shaper designed on its coupled frequencies: the theoretical residual
    # V(omega, zeta) of these shapers is 0 at the design frequencies, so after the release and
    # the shaper's delay the residual is the integrator's, far below TORB's (EI's v_tol is
    # held mode by mode on the library, tests/joystick.rs)
    u = make_unit("joystick")
    r = Run(u, command=JOYSTICK, live_shaper=SHAPER[shaper], model=MODEL["linear"], v_demand=0.25)
    r.run([(1.5, 0.0)], 8.0, name="v_demand")
    assert not u.get("moving")
    r.check_limits()
    t, x, v, a, _ = r.rows[-1]
    assert abs(v) < 1e-9 and a == 0.0
    moving = [row for row in r.rows if row[3] != 0.0]
    stop = moving[-1][0] + H
    residual = mean([row[4] for row in r.window(stop, 8.0)])
    reference = torb_residual(make_unit, x, 8.0 - stop, model=MODEL["linear"])
    assert residual < 1e-4 * reference, f"residual {residual:e}, TORB's {reference:e}"


def two_instances(make_unit, schedule, t_end, a_values, b_values):
    """A (target) drives B (external): B.u_acc_ext <- A.u_acc before each of B's steps."""
    a, b = make_unit("A"), make_unit("B")
    a.initialize(command=TARGET, x_target=schedule[0][1], **a_values)
    b.initialize(command=COMMAND["external"], **b_values)
    pending = list(schedule[1:])
    k, t = 0, 0.0
    rows = []
    while t < t_end - 1e-12:
        while pending and pending[0][0] <= t + 1e-12:
            a.set(x_target=pending.pop(0)[1])
        u_acc = a.get("u_acc")
        b.set(u_acc_ext=u_acc)
        assert do_step(b, t, H) == 0
        assert do_step(a, t, H) == 0
        k += 1
        t = k * H
        rows.append((t, b.get("x"), b.get("v"), u_acc, b.get("vib_amp"), a.get("x"), a.get("t_arrival")))
    return a, b, rows


MID_MOVE_THEN_AT_REST = [(0.0, 0.3), (0.8, 0.6), (10.0, 1.2)]
TWICE_CHANGED = [(0.0, 0.6), (1.0, 0.3), (2.0, 1.2)]


@pytest.mark.parametrize(
    "case, schedule, a_values, b_values, fraction",
    [
        # 0.3 m, changed to 0.6 m at 0.8 s (mid-move); at rest there, then on to 1.2 m at 10 s
        ("same_depth", MID_MOVE_THEN_AT_REST, {"robust_h": 0.0}, {}, 0.01),
        ("depth_20_percent_off", MID_MOVE_THEN_AT_REST, {"robust_h": 0.3}, {"h": 0.025 * 1.2}, 0.05),
        # two changes in mid-move (see test_a_target_changed_twice_in_mid_move)
        ("twice_changed_same_depth", TWICE_CHANGED, {"robust_h": 0.0}, {}, 0.01),
        # without A's corrections (replan_interval = 0) B keeps 5.4 % here: robust_tol bounds
        # each sampled plant's residual at the arrival by a fraction of TORB's over Table 1's
        # d = 0.6 m, and this move is 1.2 m (5.2 % with both plants linear); with them, 3.2 %
        ("twice_changed_depth_20_percent_off", TWICE_CHANGED, {"robust_h": 0.3}, {"h": 0.025 * 1.2}, 0.05),
    ],
)
def test_two_instances_a_controls_b(make_unit, case, schedule, a_values, b_values, fraction):
    window = 8.0
    t_end = schedule[-1][0] + 12.0
    a, b, rows = two_instances(make_unit, schedule, t_end, a_values, b_values)
    assert a.get("replans") == len(schedule)
    # B follows A's jib to rounding: the same pieces held over the same steps
    assert max(abs(r[1] - r[5]) for r in rows) < 1e-9
    for r in rows:
        assert abs(r[3]) <= A_MAX * (1 + 1e-9) and abs(r[2]) <= V_MAX * (1 + 1e-9)
    # every move that ends (the plan in force arrives before the next change) ends at rest at
    # its target, its residual over what TORB keeps after the same displacement on B's plant
    ends = []
    for i, (t_i, x_i) in enumerate(schedule):
        t_next = schedule[i + 1][0] if i + 1 < len(schedule) else t_end
        arrival = [r for r in rows if abs(r[0] - t_next) < 1e-9][0][6]
        if arrival > t_next:
            continue
        at = [r for r in rows if abs(r[0] - t_next) < 1e-9][0]
        assert abs(at[1] - x_i) < 1e-6 and abs(at[2]) < 1e-9, (case, x_i, at)
        ends.append((arrival, min(arrival + window, t_next), x_i))
    assert ends and ends[-1][2] == schedule[-1][1], ends
    previous = 0.0
    for k, (arrival, until, x_i) in enumerate(ends):
        residual = mean([r[4] for r in rows if arrival <= r[0] <= until])
        reference = torb_residual(make_unit, x_i - previous, until - arrival, **b_values)
        previous = x_i
        print(f"two instances, {case}, move {k + 1} to {x_i} m: residual {residual:.3e}, TORB's {reference:.3e}, {100 * residual / reference:.2f} %")
        assert residual < fraction * reference, f"{case} to {x_i}: residual {residual:e}, TORB's {reference:e}"


def test_the_readme_input_file_example(fmu_path):
    # README: fmpy simulate crane.fmu --start-values command 14 robust_h 0 --input-file
    # docs/targets.csv; FMPy interpolates the input, so the same target arrives a rounding
    # error apart, which is no change (no re-plan)
    from fmpy import simulate_fmu
    from fmpy.util import read_csv

    csv = ROOT / "docs" / "targets.csv"
    out = simulate_fmu(
        fmu_path,
        start_values={"command": TARGET, "robust_h": 0.0},
        input=read_csv(str(csv)),
        stop_time=14.0,
        output_interval=0.01,
        output=["x", "v", "u_acc", "replans", "moving", "x_target_used"],
    )
    last = out[-1]
    assert last["replans"] == 3 and not last["moving"]
    assert abs(last["x"] - 1.2) < 1e-6 and abs(last["v"]) < 1e-9 and last["x_target_used"] == 1.2
    assert max(abs(out["u_acc"])) <= A_MAX * (1 + 1e-9)


def test_both_descriptions_run_a_target_from_its_start_value(unit_path):
    # FMI 2.0 and FMI 3.0 take the same Instance methods: x_target = 0.6 at initialization
    from fmpy import simulate_fmu

    out = simulate_fmu(
        unit_path,
        start_values={"command": TARGET, "robust_h": 0.0, "x_target": 0.6},
        stop_time=6.0,
        output_interval=0.01,
        output=["x", "v", "replans", "t_arrival", "moving"],
    )
    last = out[-1]
    assert out[0]["moving"] and not last["moving"]
    assert last["replans"] == 1 and last["t_arrival"] < 6.0
    assert abs(last["x"] - 0.6) < 1e-6 and abs(last["v"]) < 1e-9


def test_fmu_states_carry_the_shaper_bit_for_bit(make_unit):
    u = make_unit("joystick")
    r = Run(u, command=JOYSTICK, live_shaper=SHAPER["ei"], v_demand=0.3)
    r.run([], 0.737, name="v_demand")
    u.set(v_demand=-0.1)
    blob = u.fmu.serializeFMUstate(u.fmu.getFMUstate())
    r.run([(1.2, 0.0)], 4.0, name="v_demand")
    after = r.rows[-1]
    u.fmu.setFMUstate(u.fmu.deSerializeFMUstate(blob))
    u.time = 0.737
    u.set(v_demand=-0.1)
    r2 = Run.__new__(Run)
    r2.u, r2.rows, r2.statuses = u, [], []
    r2.run([(1.2, 0.0)], 4.0, name="v_demand")
    assert r2.rows[-1] == after


def test_a_robust_bound_too_tight_keeps_the_plan_warns_and_goes_on(make_unit):
    # every sampled plant over +-60 % depth and cable length within 1e-10 of TORB's residual:
    # no plan up to the bound; the jib stays at rest (the plan in force), the run goes on
    u = make_unit("robust")
    r = Run(u, command=TARGET, robust_h=0.6, robust_a=0.6, robust_tol=1e-10, replan_interval=0.0)
    r.run([(0.0, 0.3)], 1.0)
    assert r.statuses[0] == 1 and sum(r.statuses) == 1
    warnings = [m for s, c, m in u.messages if c == "logStatusWarning"]
    assert len(warnings) == 1 and "no plan of up to" in warnings[0] and "robust_h = 0.6" in warnings[0], warnings
    assert u.get("replans") == 1 and u.get("x_target_used") == 0.0 and not u.get("moving")
    assert all(row[1] == 0.0 and row[3] == 0.0 for row in r.rows)


def test_spill_max_bounds_the_wave_of_every_plan_at_the_grid_instants(make_unit):
    # on the linear model (the design model) the nominal wave |delta| stays within spill_max at
    # every grid instant of each plan (every 0.01 s from a change on the 1 ms steps); the
    # limit, a little above half of the unlimited plan's peak, makes the move longer
    def run(**extra):
        u = make_unit("target")
        r = Run(u, command=TARGET, robust_h=0.0, x_target=1.2, model=MODEL["linear"], replan_interval=0.0,
                **extra)
        deltas = []
        while u.time < 8.0 - 1e-12:
            k = round(u.time / H)
            assert do_step(u, u.time, H) == 0
            u.time = (k + 1) * H
            r.record()
            if (k + 1) % 10 == 0:
                deltas.append(abs(u.get("delta")))
        return u, max(deltas)

    free, peak = run()
    spill_max = 0.6 * peak
    limited, limited_peak = run(spill_max=spill_max)
    assert limited_peak <= spill_max * (1 + 1e-6), f"|delta| {limited_peak} m above spill_max {spill_max} m"
    assert limited.get("t_arrival") > free.get("t_arrival")
    assert abs(limited.get("x") - 1.2) < 1e-6 and abs(limited.get("v")) < 1e-9

"""The unit's behaviour as an FMU: an external command, saved and serialized
states, bad parameters, several instances in one process."""

import math

import numpy as np
import pytest
from conftest import COMMAND, DECEL, simulate
from fmpy.fmi1 import FMICallException

WATCH = ["x", "v", "u_acc", "theta", "theta_dot", "delta", "F_wall", "vib_amp", "psi", "q[1]", "q_dot[1]"]

# TORB for Table 1: +a_max until v_f/a_max, cruise until d/v_f, −a_max until T
A_MAX, V_MAX, D = 0.9, 0.3, 0.6
T1, T2 = V_MAX / A_MAX, D / V_MAX
T_END = T2 + T1


def torb_accel(t_mid):
    return A_MAX if t_mid < T1 else (-A_MAX if T2 <= t_mid < T_END else 0.0)


def test_external_command_reproduces_internal_torb(make_unit):
    h = 1e-3
    grid = sorted(set([k * h for k in range(1, 3001)]) | {T1, T2, T_END})
    internal, external = make_unit("internal"), make_unit("external")
    internal.initialize(command=COMMAND["torb"])
    external.initialize(command=COMMAND["external"])
    t = 0.0
    worst = 0.0
    for t_next in grid:
        external.set(u_acc_ext=torb_accel(0.5 * (t + t_next)))
        for u in (internal, external):
            u.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        t = t_next
        for name in ["x", "v", "theta", "theta_dot", "delta", "q[1]"]:
            a, b = internal.get(name), external.get(name)
            worst = max(worst, abs(a - b))
    assert worst <= 1e-6, f"external run differs from the internal TORB by {worst}"
    assert external.get("x") == pytest.approx(D, abs=1e-9)
    assert external.get("v") == pytest.approx(0.0, abs=1e-9)


def outputs(unit):
    return [unit.get(n) for n in WATCH]


def run_from(unit, t0, t1):
    unit.time = t0
    trace = []
    k = round(t0 / 1e-3)
    while unit.time < t1 - 1e-12:
        unit.fmu.doStep(currentCommunicationPoint=unit.time, communicationStepSize=1e-3)
        k += 1
        unit.time = k * 1e-3
        trace.append(outputs(unit))
    return trace


def test_saved_state_reproduces_outputs_bit_for_bit(make_unit):
    u = make_unit()
    u.initialize(h=0.05, n_modes=3)
    run_from(u, 0.0, 1.0)
    state = u.fmu.getFMUstate()
    first = run_from(u, 1.0, 2.5)
    u.fmu.setFMUstate(state)
    second = run_from(u, 1.0, 2.5)
    assert first == second, "restoring the state and stepping again gives identical outputs"
    u.fmu.freeFMUstate(state)


def test_serialized_state_reproduces_outputs_in_another_instance(make_unit):
    a = make_unit("a")
    a.initialize(h=0.05, n_modes=3)
    run_from(a, 0.0, 1.2)
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    assert len(blob) > 0
    first = run_from(a, 1.2, 3.0)
    b = make_unit("b")
    b.initialize(h=0.05, n_modes=3)
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    second = run_from(b, 1.2, 3.0)
    assert first == second


def test_two_instances_stepped_alternately_match_each_alone(make_unit):
    def trace(units, steps=3000):
        out = {u: [] for u in units}
        for k in range(steps):
            for u in units:
                u.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
                out[u].append((u.get("theta"), u.get("delta"), u.get("x")))
        return [out[u] for u in units]

    alone = {}
    for h in (0.025, 0.15):
        u = make_unit(f"alone-{h}")
        u.initialize(h=h)
        alone[h] = trace([u])[0]
        u.free()
    shallow, deep = make_unit("shallow"), make_unit("deep")
    shallow.initialize(h=0.025)
    deep.initialize(h=0.15)
    together = trace([shallow, deep])
    assert together[0] == alone[0.025], "the shallow instance is unaffected by the deep one"
    assert together[1] == alone[0.15], "the deep instance is unaffected by the shallow one"
    assert together[0][-1] != together[1][-1]


BAD = [
    ({"W": 0.0}, "W"),
    ({"h": 0.6}, "h"),
    ({"h": -0.01}, "h"),
    ({"zeta": 1.5}, "zeta"),
    ({"I_c": -1.0}, "I_c"),
    ({"n_modes": 0}, "n_modes"),
    ({"n_modes": 31}, "n_modes"),
    ({"a_max": 0.0}, "a_max"),
    ({"dtau": 0.05}, "a_max"),  # infeasible: an amplitude above a_max
    ({"command": 6, "d": 0.01}, "d = 0.01"),  # TO ZV's stage within [0, v_f] is too long for 1 cm
    ({"rtol": 0.0}, "rtol"),
]


@pytest.mark.parametrize("values,named", BAD, ids=[f"{list(v)[0]}={list(v.values())[0]}" for v, _ in BAD])
def test_bad_parameter_fails_initialization_with_message(make_unit, values, named):
    u = make_unit()
    u.fmu.setupExperiment(startTime=0.0)
    u.set(**values)
    u.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        u.fmu.exitInitializationMode()
    log = u.log_text()
    assert named in log, f"the log names {named!r}:\n{log}"
    # the process survives and the instance refuses to step
    with pytest.raises(FMICallException):
        u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)


def test_process_survives_and_a_good_instance_still_runs(make_unit):
    bad = make_unit("bad")
    bad.fmu.setupExperiment(startTime=0.0)
    bad.set(W=-1.0)
    bad.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        bad.fmu.exitInitializationMode()
    good = make_unit("good")
    good.initialize()
    good.step_to(4.0)
    assert good.get("x") == pytest.approx(D, abs=1e-9)


def test_call_in_wrong_state_is_an_error_with_a_message(make_unit):
    u = make_unit()
    with pytest.raises(FMICallException):
        u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert "doStep" in u.log_text() or "DoStep" in u.log_text()


def test_mismatched_communication_point_is_rejected(make_unit):
    u = make_unit()
    u.initialize()
    u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    with pytest.raises(FMICallException):
        u.fmu.doStep(currentCommunicationPoint=0.5, communicationStepSize=1e-3)


def test_reset_returns_to_defaults_and_runs_again(make_unit):
    u = make_unit()
    u.initialize(h=0.15)
    u.step_to(0.5)
    u.fmu.reset()
    u.time = 0.0
    u.initialize()
    assert u.get("h") == 0.025
    assert u.get("dtau_used") == pytest.approx(0.24)


def test_modes_beyond_n_modes_are_zero(fmu_path):
    res = simulate(fmu_path, {"h": 0.05, "n_modes": 3}, stop_time=2.0, output=["q[3]", "q[4]", "omega_n[4]", "omega_n[5]"])
    assert np.max(np.abs(res["q[3]"])) > 0.0
    assert np.all(res["q[4]"] == 0.0)
    assert res["omega_n[4]"][-1] > 0.0, "n + 1 = 4 coupled frequencies"
    assert res["omega_n[5]"][-1] == 0.0


def test_natural_frequencies_are_ordered_and_swing_is_near_pendulum(fmu_path):
    res = simulate(fmu_path, {"n_modes": 5}, stop_time=0.01, output=[f"omega_n[{k}]" for k in range(1, 8)])
    w = [res[f"omega_n[{k}]"][-1] for k in range(1, 7)]
    assert all(a < b for a, b in zip(w, w[1:]))
    assert res["omega_n[7]"][-1] == 0.0
    # the swing mode lies near a rigid pendulum of length a + H/2 (within 20 %)
    assert w[0] == pytest.approx(math.sqrt(9.81 / 0.55), rel=0.2)


def test_mirrored_deceleration_through_fmu_matches_spec_time(fmu_path):
    res = simulate(fmu_path, {"decel": DECEL["mirrored"]}, stop_time=3.5, output=["T", "x"])
    assert res["T"][-1] == pytest.approx(3.19, abs=0.01)

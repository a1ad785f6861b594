"""crane.fmu and crane-fmi3.fmu through Model Exchange (FMI 2.0 and FMI 3.0): FMPy's CVODE (SUNDIALS) integrates the unit's
continuous states from its derivatives, stopping at the time events the unit announces. This
is an independent integrator checking the core's own (Dormand–Prince), on every MODEL.md §7 row.
"""

import ctypes
import subprocess

import numpy as np
import pytest
from conftest import COMMAND, DECEL, MODEL, Callbacks, simulate
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Model
from fmpy.fmi1 import FMICallException
from spec_tables import AMPLITUDE_TOL, PSI_REL_TOL, ROW_IDS, ROWS, T_TOL, TORB_T
from test_package import BIN

NX = 65
RTOL = 1e-10


def simulate_me(fmu_path, start_values=None, stop_time=None, output=None, input=None, output_interval=1e-3):
    return simulate_fmu(
        fmu_path,
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=RTOL,
        start_values=start_values or {},
        stop_time=stop_time,
        output_interval=output_interval,
        output=output,
        input=input,
    )


def test_model_exchange_is_declared_with_65_states(model_description):
    md = model_description
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "crane"
    assert md.numberOfEventIndicators == 0
    states = [d.variable.derivative.name for d in md.derivatives]
    assert len(states) == NX
    assert states[:2] == ["theta", "q[1]"] and states[31:33] == ["theta_dot", "q_dot[1]"]
    assert states[-3:] == ["x", "v", "psi_integral"]
    for d in md.derivatives:
        assert d.variable.name == f"der({d.variable.derivative.name})"


def test_fmpy_simulate_cli_model_exchange_without_start_values(unit_path, tmp_path):
    out = tmp_path / "me.csv"
    done = subprocess.run(
        [str(BIN / "fmpy"), "simulate", unit_path, "--interface-type", "ModelExchange", "--output-file", str(out)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    lines = out.read_text().splitlines()
    names = [n.strip('"') for n in lines[0].split(",")]
    # Booleans (the output `moving`) are written True / False
    last = dict(zip(names, (float(v == "True") if v in ("True", "False") else float(v) for v in lines[-1].split(","))))
    # the default experiment (6 s) covers the default move: the jib stands at d = 0.6 m (to
    # CVODE's default relative tolerance, 1e-5)
    assert last["time"] == pytest.approx(6.0)
    assert last["x"] == pytest.approx(0.6, abs=1e-4)


def test_default_maneuver_through_model_exchange_ends_at_rest(unit_path):
    res = simulate_me(unit_path, stop_time=6.0, output=["x", "v", "T", "vib_amp"])
    end = res[-1]
    assert end["x"] == pytest.approx(0.6, abs=1e-7)
    assert end["v"] == pytest.approx(0.0, abs=1e-7)


OUTPUTS = ["A[1]", "A[2]", "A[3]", "A[4]", "A[5]", "T", "t_a", "psi", "x", "v", "vib_amp", "theta", "q[1]"]


@pytest.mark.parametrize("row", ROWS, ids=ROW_IDS)
def test_spec_row_through_cvode(fmu_path, unit_path, row):
    """MODEL.md §7 through Model Exchange and CVODE (rtol 1e-10); the residual at T within 1e-6
    of the Co-Simulation value (the core's integrator, rtol 1e-9)."""
    h, dtau, smallest, amps, psi, t_total = row
    start = {"h": h, "decel": DECEL["mirrored"], "dtau": 0.0 if smallest else dtau}
    cs = simulate(fmu_path, start, stop_time=4.0, output=["T"])
    T = float(cs[-1]["T"])
    cs = simulate(fmu_path, start, stop_time=T, output=OUTPUTS)[-1]
    me = simulate_me(unit_path, start, stop_time=T, output=OUTPUTS)
    end = me[-1]
    assert end["time"] == pytest.approx(T, abs=1e-12)
    for k, want in enumerate(amps, start=1):
        assert end[f"A[{k}]"] == pytest.approx(want, abs=AMPLITUDE_TOL), f"A[{k}]"
    assert end["T"] == pytest.approx(t_total, abs=T_TOL)
    assert end["psi"] == pytest.approx(psi, rel=PSI_REL_TOL)
    # the importer integrated the jib too: at rest at x = d at T
    assert end["x"] == pytest.approx(0.6, abs=1e-7)
    assert end["v"] == pytest.approx(0.0, abs=1e-7)
    # eq. (15) at T: the two integrators agree
    assert abs(end["vib_amp"] - cs["vib_amp"]) < 1e-6, (end["vib_amp"], cs["vib_amp"])
    assert end["psi"] == pytest.approx(cs["psi"], rel=1e-6)
    assert end["theta"] == pytest.approx(cs["theta"], abs=1e-7)


@pytest.mark.parametrize("n_modes", [1, 2, 5])
def test_psi_stops_at_the_acceleration_stages_end_in_both_interfaces(fmu_path, unit_path, n_modes):
    """Ψ is the RMS of δ over [0, min(t, t_a)]: after t_a it does not change, through
    Co-Simulation (the dense output at 1 ms points) and through Model Exchange (CVODE, whose
    quadrature state has a zero derivative after the time event at t_a), and the two agree
    at T. For n = 2 the design's t_a = m·Δτ once lay an ulp after the stage's last switch, and
    Ψ through Co-Simulation grew after t_a: the cruise counted as inside the window."""
    start = {"n_modes": n_modes}
    T = float(simulate(fmu_path, start, stop_time=4.0, output=["T"])[-1]["T"])
    out = ["t_a", "psi"]
    cs = simulate(fmu_path, start, stop_time=T, output=out)
    me = simulate_me(unit_path, start, stop_time=T, output=out)
    t_a = float(cs[-1]["t_a"])
    assert 0.0 < t_a < T
    for name, res in [("Co-Simulation", cs), ("Model Exchange", me)]:
        after = res["psi"][res["time"] >= t_a]
        assert len(after) > 100, name
        assert np.all(after == after[0]), f"{name}: Ψ after t_a from {after[0]} to {after.max()} mm"
    assert me[-1]["psi"] == pytest.approx(cs[-1]["psi"], rel=1e-6)


def test_torb_through_model_exchange(unit_path):
    res = simulate_me(unit_path, {"command": COMMAND["torb"]}, stop_time=3.0, output=["T", "x", "v"])
    end = res[-1]
    assert end["T"] == pytest.approx(TORB_T, abs=T_TOL)
    assert end["x"] == pytest.approx(0.6, abs=1e-7)
    assert end["v"] == pytest.approx(0.0, abs=1e-7)


def test_external_input_is_held_between_events(fmu_path, unit_path):
    """u_acc_ext as a piecewise-constant input: +0.5 m/s² for 0.4 s, −0.5 for 0.4 s, then 0.
    FMPy makes each change an input event; the jib then stands at x = 0.5·0.4² = 0.08 m at
    rest (exact kinematics), and the swing and slosh agree with the Co-Simulation run."""
    signal = np.array(
        [(0.0, 0.5), (0.4, 0.5), (0.4, -0.5), (0.8, -0.5), (0.8, 0.0), (3.0, 0.0)],
        dtype=[("time", np.float64), ("u_acc_ext", np.float64)],
    )
    start = {"command": COMMAND["external"]}
    out = ["x", "v", "u_acc", "theta", "q[1]", "vib_amp"]
    me = simulate_me(unit_path, start, stop_time=3.0, output=out, input=signal)
    cs = simulate_fmu(fmu_path, start_values=start, stop_time=3.0, output_interval=1e-3, output=out, input=signal)
    end = me[-1]
    assert end["x"] == pytest.approx(0.08, abs=1e-8)
    assert end["v"] == pytest.approx(0.0, abs=1e-9)
    assert end["u_acc"] == 0.0
    i = np.searchsorted(me["time"], 0.2)
    assert me[i]["u_acc"] == 0.5 and me[i]["v"] == pytest.approx(0.5 * me[i]["time"], abs=1e-9)
    assert end["theta"] == pytest.approx(cs[-1]["theta"], abs=1e-7)
    assert end["q[1]"] == pytest.approx(cs[-1]["q[1]"], abs=1e-7)
    assert abs(end["vib_amp"] - cs[-1]["vib_amp"]) < 1e-6
    assert end["vib_amp"] > 1e-3, "the unshaped move leaves a swing"


class MeUnit:
    """One Model Exchange instance driven call by call."""

    def __init__(self, unzipped, model_description, name="me"):
        md = model_description
        self.md = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.messages = []
        self.callbacks = Callbacks(self.messages)
        self.fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="crane", instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks.struct, loggingOn=True)
        self.t = 0.0

    def init(self, **start):
        self.fmu.setupExperiment(startTime=0.0)
        for name, value in start.items():
            v = self.variables[name]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            else:
                self.fmu.setInteger([v.valueReference], [int(value)])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return self.fmu.newDiscreteStates()

    def real(self, name):
        return self.fmu.getReal([self.variables[name].valueReference])[0]

    def _states(self):
        x = (ctypes.c_double * NX)()
        self.fmu.fmi2GetContinuousStates(self.fmu.component, x, NX)
        return list(x)

    def derivatives(self):
        dx = (ctypes.c_double * NX)()
        self.fmu.fmi2GetDerivatives(self.fmu.component, dx, NX)
        return list(dx)

    def set_states(self, x):
        arr = (ctypes.c_double * len(x))(*x)
        return self.fmu.fmi2SetContinuousStates(self.fmu.component, arr, len(x))

    def euler_to(self, t_end, h=1e-4):
        """Explicit Euler from the current time to t_end (the test needs a deterministic
        sequence of calls, not accuracy)."""
        t = self.t
        while t < t_end - 1e-12:
            dt = min(h, t_end - t)
            x = np.array(self._states()) + dt * np.array(self.derivatives())
            t += dt
            self.fmu.setTime(t)
            self.set_states(list(x))
        self.t = t


@pytest.fixture
def me_unit(unzipped, model_description):
    units = []

    def make():
        u = MeUnit(unzipped, model_description)
        units.append(u)
        return u

    yield make
    for u in units:
        u.fmu.freeInstance()


def test_state_save_and_restore_repeat_the_derivatives_bit_for_bit(me_unit):
    a = me_unit()
    info = a.init()
    assert info[4] and info[5] > 0.0, "the first switch of the command is a time event"
    a.fmu.enterContinuousTimeMode()
    a.t = 0.0
    a.euler_to(0.1)
    saved = a.fmu.getFMUState()
    blob = a.fmu.serializeFMUState(saved)
    a.euler_to(0.2)
    first = (a._states(), a.derivatives(), a.real("psi"), a.real("vib_amp"))
    a.fmu.setFMUState(saved)
    a.t = 0.1
    a.euler_to(0.2)
    again = (a._states(), a.derivatives(), a.real("psi"), a.real("vib_amp"))
    assert again == first
    # a fresh Model Exchange instance restores the serialized state
    b = me_unit()
    b.init()
    b.fmu.setFMUState(b.fmu.deserializeFMUState(blob))
    b.t = 0.1
    b.euler_to(0.2)
    assert (b._states(), b.derivatives(), b.real("psi"), b.real("vib_amp")) == first


def test_time_events_are_the_switch_times(me_unit):
    """For the MSIC of Table 2 (Δτ = 0.24 s, n = 1), the events are k·Δτ during the
    acceleration stage, and nothing is announced after T."""
    u = me_unit()
    info = u.init(h=0.025, decel=DECEL["mirrored"], dtau=0.24)
    T = u.real("T")
    events = []
    t = 0.0
    while info[4]:
        assert info[5] > t
        t = info[5]
        events.append(t)
        u.fmu.enterContinuousTimeMode()
        u.fmu.setTime(t)
        u.fmu.enterEventMode()
        info = u.fmu.newDiscreteStates()
    assert events[:5] == pytest.approx([0.24 * k for k in range(1, 6)], abs=1e-12)
    assert events[-1] == pytest.approx(T, abs=1e-12)


def test_wrong_calls_are_errors_not_crashes(me_unit):
    u = me_unit()
    u.init()
    # Co-Simulation's fmi2DoStep on a Model Exchange instance
    do_step = u.fmu.dll.fmi2DoStep
    do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    assert do_step(u.fmu.component, 0.0, 1e-3, 1) == 3
    u.fmu.reset()
    u.init()
    u.fmu.enterContinuousTimeMode()
    with pytest.raises(FMICallException):
        u.set_states([0.0] * 64)
    assert "has 64 values: this FMU has 65 continuous states" in u.messages[-1][2]
    u.fmu.reset()
    u.init()
    u.fmu.enterContinuousTimeMode()
    x = u._states()
    x[5] = float("nan")
    with pytest.raises(FMICallException):
        u.set_states(x)
    assert "continuous state 5 (q[5]) = NaN is not allowed" in u.messages[-1][2]
    u.fmu.reset()
    u.init()
    with pytest.raises(FMICallException):
        u.fmu.setTime(float("inf"))
    assert "fmi2SetTime(inf s) is not allowed" in u.messages[-1][2]


# ---- the finite-difference Jacobian an importer forms by perturbing each state ----

# Table 1 (SPEC.md §1), set explicitly below, and a depth and mode count of the paper's study
TABLE1 = {"W": 0.25, "H": 0.50, "a": 0.30, "m_c": 10.0, "I_c": 0.01, "rho": 1000.0, "zeta": 0.01, "g": 9.81}
JACOBIAN_CASE = {**TABLE1, "h": 0.05, "n_modes": 3}
NMAX = 30  # sloshing modes the unit exposes as states (SPEC: 65 = 2·30 + 5)


def linear_state_matrix(W, H, h, a, m_c, I_c, rho, zeta, g, n_modes):
    """The state matrix F of the linear model (5a), (5b) for x = [θ, q_1..q_n, θ̇, q̇_1..q̇_n],
    from the equivalent mechanical model of SPEC.md §2 (corrected): M ẍ + C ẋ + K x = b ü, so
    F = [[0, I], [−M⁻¹K, −M⁻¹C]]."""
    n = n_modes
    m_f = rho * W * h
    r = h / W
    j = 2.0 * np.arange(1, n + 1) - 1.0
    m = 8 * m_f * np.tanh(j * np.pi * r) / (np.pi**3 * j**3 * r)
    hi = h * (0.5 - np.tanh(j * np.pi * r / 2) / (j * np.pi * r / 2))
    w2 = (j * np.pi * g / W) * np.tanh(j * np.pi * r)
    m0 = m_f - m.sum()
    h0 = -(m * hi).sum() / m0
    I_F = (m_f / 12) * (h**2 - 3 * W**2 + (768 * W**3 / (np.pi**5 * h)) * (np.tanh(j * np.pi * h / (2 * W)) / j**5).sum())
    I0 = I_F - m0 * h0**2 - (m * hi**2).sum()
    L = a + H - h / 2
    l_c, l0, li = a + H / 2, L + h0, L + hi
    I_eq = I_c + m_c * l_c**2 + I0 + m0 * l0**2 + (m * li**2).sum()
    M_l = m_c * l_c + m0 * l0 + (m * li).sum()
    M = np.eye(n + 1)
    M[0, 0] = I_eq
    M[0, 1:] = -m * li
    M[1:, 0] = -li
    K = np.zeros((n + 1, n + 1))
    K[0, 0] = M_l * g
    K[0, 1:] = -g * m
    K[1:, 0] = -g
    K[1:, 1:] = np.diag(w2)
    C = np.zeros((n + 1, n + 1))
    C[1:, 1:] = np.diag(2 * zeta * np.sqrt(w2))
    F = np.zeros((2 * n + 2, 2 * n + 2))
    F[: n + 1, n + 1 :] = np.eye(n + 1)
    F[n + 1 :, : n + 1] = -np.linalg.solve(M, K)
    F[n + 1 :, n + 1 :] = -np.linalg.solve(M, C)
    return F


def expected_jacobian(case):
    """The 65 × 65 Jacobian of the unit's derivatives at rest: F on the plant's states (θ at
    0, q_k at k, θ̇ at 31, q̇_k at 31 + k), der(x) = v, and zeros elsewhere (the modes beyond
    n_modes, der(v) = u_acc_ext, der(psi_integral) = δ², whose gradient 2δ vanishes at rest)."""
    n = case["n_modes"]
    F = linear_state_matrix(**case)
    at = list(range(0, n + 1)) + list(range(NMAX + 1, NMAX + 2 + n))
    J = np.zeros((NX, NX))
    J[np.ix_(at, at)] = F
    J[62, 63] = 1.0
    return J


class JacobianUnit:
    """A Model Exchange instance of either version at rest (command = external, u_acc_ext = 0)
    in continuous-time mode, with fmi2SetReal/fmi3SetFloat64 on one state and the derivatives."""

    def __init__(self, unit_path, case, model):
        from fmpy import extract, read_model_description
        from fmpy.fmi3 import FMU3Model

        md = read_model_description(unit_path)
        self.md = md
        self.messages = []
        self.states = [d.variable.derivative.valueReference for d in md.derivatives]
        names = {v.name: v for v in md.modelVariables}
        unzipped = extract(unit_path)
        start = {**case, "command": COMMAND["external"], "model": model}
        self.fmi3 = md.fmiVersion.startswith("3")
        if self.fmi3:
            self.fmu = FMU3Model(guid=md.instantiationToken, unzipDirectory=unzipped, modelIdentifier="crane",
                                 instanceName="jacobian")
            self.fmu.instantiate(loggingOn=True,
                                 logMessage=lambda env, st, cat, msg: self.messages.append(msg.decode()))
            for name, value in start.items():
                vr = [names[name].valueReference]
                if names[name].type == "Float64":
                    self.fmu.setFloat64(vr, [float(value)])
                elif names[name].type == "Enumeration":
                    self.fmu.setInt64(vr, [int(value)])
                else:
                    self.fmu.setInt32(vr, [int(value)])
            self.fmu.enterInitializationMode(startTime=0.0)
            self.fmu.exitInitializationMode()
            self.fmu.updateDiscreteStates()
        else:
            self.callbacks = Callbacks(self.messages)
            self.fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="crane",
                                 instanceName="jacobian")
            self.fmu.instantiate(callbacks=self.callbacks.struct, loggingOn=True)
            self.fmu.setupExperiment(startTime=0.0)
            for name, value in start.items():
                vr = [names[name].valueReference]
                if names[name].type == "Real":
                    self.fmu.setReal(vr, [float(value)])
                else:
                    self.fmu.setInteger(vr, [int(value)])
            self.fmu.enterInitializationMode()
            self.fmu.exitInitializationMode()
            self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()

    def set_state(self, k, value):
        if self.fmi3:
            self.fmu.setFloat64([self.states[k]], [value])
        else:
            self.fmu.setReal([self.states[k]], [value])

    def derivatives(self):
        dx = (ctypes.c_double * NX)()
        if self.fmi3:
            self.fmu.getContinuousStateDerivatives(dx, NX)
        else:
            self.fmu.fmi2GetDerivatives(self.fmu.component, dx, NX)
        return np.array(dx)

    def free(self):
        self.fmu.freeInstance()


@pytest.mark.parametrize("model", ["nonlinear", "linear"])
def test_finite_difference_jacobian_at_rest_is_the_linear_state_matrix(unit_path, model):
    """An importer that forms its Jacobian by finite differences (as Model Exchange importers
    do by default) perturbs each of the 65 states with fmi2SetReal / fmi3SetFloat64 in
    continuous-time mode and reads the derivatives back. At rest (all states 0, the jib at rest
    under command = external with u_acc_ext = 0) the nonlinear plant's Jacobian is the linear
    model's: the central differences equal F of (5a), (5b), computed here from SPEC.md §2 with
    Table 1 data (h = 0.05 m, n = 3), to 1e-6."""
    u = JacobianUnit(unit_path, JACOBIAN_CASE, MODEL[model])
    try:
        assert np.all(u.derivatives() == 0.0), "at rest every derivative is 0"
        delta = 1e-5
        J = np.zeros((NX, NX))
        for k in range(NX):
            u.set_state(k, delta)
            plus = u.derivatives()
            u.set_state(k, -delta)
            minus = u.derivatives()
            u.set_state(k, 0.0)
            J[:, k] = (plus - minus) / (2 * delta)
        want = expected_jacobian(JACOBIAN_CASE)
        worst = np.unravel_index(np.argmax(np.abs(J - want)), J.shape)
        assert np.abs(J - want).max() <= 1e-6, (worst, J[worst], want[worst])
        assert np.all(u.derivatives() == 0.0), "the states set back to 0 are at rest again"
        assert not any("cannot be set" in str(m) for m in u.messages), u.messages
    finally:
        u.free()

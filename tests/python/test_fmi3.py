"""The FMI 3.0 unit crane-fmi3.fmu (Co-Simulation) through FMPy, as a user would load it.

The unit is packaged by `crane fmu` beside crane.fmu (`crane.fmu` -> `crane-fmi3.fmu`, or the
path in CRANE_FMU3). Its numbers are held against MODEL.md §7 (spec_tables.py), as the FMI 2.0
unit's are in test_paper_tables.py, and its variables against the FMI 2.0 description.
"""

import ctypes
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64, fmi3Int32, fmi3ValueReference
from spec_tables import AMPLITUDE_TOL, PSI_REL_TOL, T_TOL, TABLE2, TABLE3

BIN_DIR = pathlib.Path(sys.executable).parent
D = 0.6  # m, the distance of Table 1


@pytest.fixture(scope="module")
def md3(fmu3_path):
    return read_model_description(fmu3_path)


@pytest.fixture(scope="module")
def unzipped3(fmu3_path):
    d = extract(fmu3_path, unzipdir=tempfile.mkdtemp(prefix="crane_fmu3_"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


class Unit3:
    """One FMI 3.0 Co-Simulation instance driven call by call, with its log captured."""

    def __init__(self, unzipped, md, name="crane3", **instantiate):
        self.md = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.messages = []

        def log_message(env, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.fmu = FMU3Slave(
            guid=md.instantiationToken,
            unzipDirectory=unzipped,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(loggingOn=True, logMessage=log_message, **instantiate)
        self.time = 0.0
        self.freed = False

    def vr(self, name):
        return self.variables[name].valueReference

    def set(self, **values):
        for name, value in values.items():
            v = self.variables[name]
            if v.type == "Float64":
                self.fmu.setFloat64([v.valueReference], [float(value)])
            elif v.type == "Int32":
                self.fmu.setInt32([v.valueReference], [int(value)])
            elif v.type == "Enumeration":
                self.fmu.setInt64([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                self.fmu.setString([v.valueReference], [str(value)])

    def get(self, name):
        v = self.variables[name]
        getter = {"Float64": self.fmu.getFloat64, "Int32": self.fmu.getInt32, "Enumeration": self.fmu.getInt64,
                  "Boolean": self.fmu.getBoolean, "String": self.fmu.getString}[v.type]
        return getter([v.valueReference])[0]

    def initialize(self, **start_values):
        self.set(**start_values)
        self.fmu.enterInitializationMode(startTime=0.0)
        self.fmu.exitInitializationMode()

    def step(self, h=1e-3):
        """One step from the instance's time; returns fmi3DoStep's out-arguments."""
        result = self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        return result

    def free(self):
        if not self.freed:
            self.freed = True
            self.fmu.freeInstance()


@pytest.fixture
def make_unit3(unzipped3, md3):
    units = []

    def make(name="crane3", **instantiate):
        u = Unit3(unzipped3, md3, name, **instantiate)
        units.append(u)
        return u

    yield make
    for u in units:
        u.free()


# ---- the archive and its description ----

def test_fmpy_validate_is_clean(fmu3_path):
    done = subprocess.run([str(BIN_DIR / "fmpy"), "validate", fmu3_path], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_fmutool_check(fmu3_path):
    # fmu-manipulation-toolbox 2.0 checks FMI 3.0 units against the FMI 3.0 XSD as well
    done = subprocess.run([str(BIN_DIR / "fmutool"), "-input", fmu3_path, "-check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "3.0" in done.stdout + done.stderr, "fmutool recognised the FMI 3.0 unit"


def test_archive_layout(fmu3_path):
    import zipfile

    names = set(zipfile.ZipFile(fmu3_path).namelist())
    assert "modelDescription.xml" in names
    assert "binaries/x86_64-linux/crane.so" in names
    assert "binaries/linux64/crane.so" not in names, "FMI 2.0 platform folders do not belong in FMI 3.0"
    assert "resources/README.txt" in names and "documentation/index.html" in names


def test_the_binaries_are_the_fmi2_units_byte_for_byte(fmu_path, fmu3_path):
    """One library serves both units: each platform's binary is the FMI 2.0 unit's."""
    import zipfile

    two, three = zipfile.ZipFile(fmu_path), zipfile.ZipFile(fmu3_path)
    pairs = [("binaries/linux64/crane.so", "binaries/x86_64-linux/crane.so"),
             ("binaries/win64/crane.dll", "binaries/x86_64-windows/crane.dll")]
    for old, new in pairs:
        assert (old in two.namelist()) == (new in three.namelist()), f"{old} and {new} go together"
        if old in two.namelist():
            assert two.read(old) == three.read(new), f"{new} is not {old}"
    assert "binaries/x86_64-linux/crane.so" in three.namelist()
    assert two.read("resources/pick_place.rhai") == three.read("resources/pick_place.rhai")


def test_description_declares_co_simulation_without_event_mode_or_early_return_and_model_exchange(md3):
    assert md3.fmiVersion == "3.0"
    cs = md3.coSimulation
    assert cs.modelIdentifier == "crane"
    assert cs.canHandleVariableCommunicationStepSize
    # FMPy keeps its FMI 2.0 attribute names for the FMI 3.0 canGetAndSetFMUState, canSerializeFMUState
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.hasEventMode
    assert not cs.canReturnEarlyAfterIntermediateUpdate
    assert not cs.providesIntermediateUpdate
    me = md3.modelExchange
    assert me is not None and me.modelIdentifier == "crane"
    states = [d.variable.derivative.name for d in md3.derivatives]
    assert len(states) == 65 and states[0] == "theta" and states[-3:] == ["x", "v", "psi_integral"]


def test_variables_match_the_fmi2_description_one_for_one(md3, model_description):
    fmi3_type = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String",
                 "Enumeration": "Enumeration"}
    two = {v.name: v for v in model_description.modelVariables}
    three = {v.name: v for v in md3.modelVariables}
    assert set(two) == set(three)
    for name, v2 in two.items():
        v3 = three[name]
        assert v3.valueReference == v2.valueReference, name
        assert v3.causality == v2.causality, name
        assert v3.variability == v2.variability, name
        assert v3.unit == v2.unit, name
        assert v3.description == v2.description, name
        assert v3.type == fmi3_type[v2.type], name
        assert str(v3.start) == str(v2.start) or (v3.start is None and v2.start is None), name
        if v2.type == "Enumeration":
            assert v3.declaredType.name == v2.declaredType.name, name
    # the independent variable FMI 3.0 requires, with the new value reference 271
    assert three["time"].causality == "independent" and three["time"].valueReference == 271
    assert {u.variable.name for u in md3.outputs} == {u.variable.name for u in model_description.outputs}
    assert ({u.variable.name for u in md3.initialUnknowns}
            == {u.variable.name for u in model_description.initialUnknowns})


# ---- runs through FMPy's own driver ----

def test_fmpy_simulate_cli_without_start_values(fmu3_path, tmp_path):
    out = tmp_path / "out.csv"
    done = subprocess.run([str(BIN_DIR / "fmpy"), "simulate", fmu3_path, "--output-file", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert len(data) > 100
    assert abs(data["x"][-1] - D) < 1e-9, "the default maneuver ends at d = 0.6 m"
    assert abs(data["v"][-1]) < 1e-9
    assert np.all(np.isfinite(data["theta"]))


# every MODEL.md §7 row through FMI 3.0 Co-Simulation: test_paper_tables.py::test_spec_row[fmi3-…]


# ---- call by call ----

WATCH = ["x", "v", "theta", "theta_dot", "q[1]", "q_dot[1]", "q[3]", "delta", "F_wall", "psi", "vib_amp"]


def trace(unit, t0, t1, h=1e-3):
    """Steps at t0 + k h up to t1; the watched outputs after each step."""
    out = []
    k0 = round(t0 / h)
    k = k0
    unit.time = t0
    while unit.time < t1 - 1e-12:
        unit.step(h)
        k += 1
        unit.time = k * h
        out.append([unit.get(n) for n in WATCH])
    return out


def test_do_step_writes_its_out_arguments(make_unit3):
    u = make_unit3()
    u.initialize()
    result = u.step(1e-3)
    # FMPy returns (eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)
    event, terminate, early, last = result
    assert (event, terminate, early) == (False, False, False)
    assert last == 1e-3
    assert u.get("time") == 1e-3


def test_saved_state_reproduces_outputs_bit_for_bit(make_unit3):
    u = make_unit3()
    u.initialize(h=0.05, n_modes=3)
    trace(u, 0.0, 1.0)
    state = u.fmu.getFMUState()
    first = trace(u, 1.0, 2.5)
    u.fmu.setFMUState(state)
    second = trace(u, 1.0, 2.5)
    assert first == second, "restoring the state and stepping again gives identical outputs"
    u.fmu.freeFMUState(state)


def test_serialized_state_restores_bit_for_bit_in_a_fresh_instance(make_unit3):
    a = make_unit3("a")
    a.initialize(h=0.05, n_modes=3)
    trace(a, 0.0, 1.2)
    blob = a.fmu.serializeFMUState(a.fmu.getFMUState())
    assert len(blob) > 0
    first = trace(a, 1.2, 3.0)
    # a fresh instance, neither initialized nor given a parameter: the state carries them
    b = make_unit3("b")
    b.fmu.setFMUState(b.fmu.deserializeFMUState(blob))
    assert b.get("h") == 0.05 and b.get("n_modes") == 3
    second = trace(b, 1.2, 3.0)
    assert first == second


def test_enumerations_are_int64_and_a_wrong_type_is_an_error_naming_it(make_unit3):
    u = make_unit3()
    u.set(decel=2)
    u.fmu.enterInitializationMode(startTime=0.0)
    assert u.get("decel") == 2 and u.get("command") == 2, "set and read as Int64"
    vr = (fmi3ValueReference * 1)(u.vr("n_modes"))
    value = (fmi3Float64 * 1)()
    # through the raw library: FMPy's wrapper raises on fmi3Error, which is the point here
    lib = u.fmu.dll
    lib.fmi3GetFloat64.restype = ctypes.c_int
    status = lib.fmi3GetFloat64(u.fmu.component, vr, ctypes.c_size_t(1), value, ctypes.c_size_t(1))
    assert status == 3, "fmi3Error"
    assert any("n_modes" in m and "Int32" in m and "Float64" in m for _, _, m in u.messages), u.messages


def test_value_count_mismatch_is_an_error(make_unit3):
    u = make_unit3()
    u.fmu.enterInitializationMode(startTime=0.0)
    lib = u.fmu.dll
    lib.fmi3GetInt32.restype = ctypes.c_int
    vr = (fmi3ValueReference * 2)(u.vr("n_modes"), u.vr("n_design"))
    values = (fmi3Int32 * 3)()
    status = lib.fmi3GetInt32(u.fmu.component, vr, ctypes.c_size_t(2), values, ctypes.c_size_t(3))
    assert status == 3
    assert any("nValues = 3" in m and "nValueReferences = 2" in m for _, _, m in u.messages), u.messages


def test_event_mode_and_early_return_are_refused_at_instantiation(unzipped3, md3):
    for flag in ("eventModeUsed", "earlyReturnAllowed"):
        messages = []
        fmu = FMU3Slave(guid=md3.instantiationToken, unzipDirectory=unzipped3, modelIdentifier="crane",
                        instanceName="refused")
        with pytest.raises(Exception, match="instantiate"):
            fmu.instantiate(loggingOn=True, logMessage=lambda env, st, cat, msg: messages.append(msg.decode()),
                            **{flag: True})
        assert any(flag in m and "not supported" in m for m in messages), messages
        fmu.freeLibrary()


def test_model_exchange_instance_gives_65_states_their_derivatives_and_time_events(unzipped3, md3):
    """fmi3InstantiateModelExchange, then the event and continuous-time calls: the first time
    event is the MSIC's first switch (Δτ = 0.24 s, Table 2), the derivatives of θ and x are
    θ̇ and v, and every state starts at rest."""
    from fmpy.fmi3 import FMU3Model

    messages = []
    fmu = FMU3Model(guid=md3.instantiationToken, unzipDirectory=unzipped3, modelIdentifier="crane",
                    instanceName="me")
    fmu.instantiate(loggingOn=True, logMessage=lambda env, st, cat, msg: messages.append(msg.decode()))
    try:
        variables = {v.name: v for v in md3.modelVariables}
        fmu.setFloat64([variables["dtau"].valueReference], [0.24])
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        need_update, terminate, _, _, defined, next_time = fmu.updateDiscreteStates()
        assert not need_update and not terminate
        assert defined and next_time == pytest.approx(0.24, abs=1e-12)
        assert fmu.getNumberOfContinuousStates() == 65
        assert fmu.getNumberOfEventIndicators() == 0
        fmu.enterContinuousTimeMode()
        x = (ctypes.c_double * 65)()
        dx = (ctypes.c_double * 65)()
        fmu.getContinuousStates(x, 65)
        fmu.getContinuousStateDerivatives(dx, 65)
        x, dx = np.array(x), np.array(dx)
        assert np.all(x == 0.0)
        assert dx[63] == pytest.approx(0.6543, abs=1e-4), "der(v) is A_1 of Table 2"
        assert dx[31] > 0.0, "theta > 0: the container lags behind the jib accelerating in +x"
        # the kinematic rows are identities: der(theta) = theta_dot, der(q[1]) = q_dot[1],
        # der(x) = v, for any state the importer sets
        moved = np.zeros(65)
        moved[31], moved[32], moved[63] = 0.02, -0.005, 0.1
        fmu.setContinuousStates((ctypes.c_double * 65)(*moved), 65)
        dx = (ctypes.c_double * 65)()
        fmu.getContinuousStateDerivatives(dx, 65)
        assert (dx[0], dx[1], dx[62]) == (0.02, -0.005, 0.1)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_a_wrong_instantiation_token_is_refused(unzipped3, md3):
    messages = []
    fmu = FMU3Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipped3,
                    modelIdentifier="crane", instanceName="stale")
    with pytest.raises(Exception, match="instantiate"):
        fmu.instantiate(loggingOn=True, logMessage=lambda env, st, cat, msg: messages.append(msg.decode()))
    assert any("instantiationToken" in m and md3.instantiationToken in m for m in messages), messages
    fmu.freeLibrary()


def test_a_maneuver_script_is_found_in_the_resources(make_unit3):
    # FMI 3.0 gives the resources as a native path; the script lives there
    u = make_unit3()
    u.set(h=0.2, maneuver="pick_place.rhai")
    u.fmu.enterInitializationMode(startTime=0.0)
    u.fmu.exitInitializationMode()
    assert u.get("T") > 0.0


# ---- the project's C importer (tests/c/importer.c), built against the official FMI 3.0 headers ----
#
# The `fmi` crate 0.8.0 (the Rust importer of tests/fmu_import.rs) cannot be used for the FMI 3.0
# unit: its FMI 3.0 modelDescription parser refuses the `unit` attribute of <Float64> (valid by
# the FMI 3.0 XSD: fmi3RealBaseAttributes), and its FMI 3.0 FMU-state functions are compiled out
# (#[cfg(false)], no serialization). The C importer runs the same scenarios through fmi3* as
# through fmi2*, with every function typed by fmi3FunctionTypes.h.

C_DIR = pathlib.Path(__file__).resolve().parents[1] / "c"


@pytest.fixture(scope="module")
def importer_values(fmu_path, unzipped, unzipped3, tmp_path_factory):
    import fmpy

    work = tmp_path_factory.mktemp("importer3")
    exe = work / "importer"
    headers = pathlib.Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", f"-I{headers}",
                    str(C_DIR / "importer.c"), "-o", str(exe), "-ldl", "-lm"], check=True, timeout=300)
    values = {}
    for version, unzip, binary, resources in [
        ("2", pathlib.Path(unzipped), "linux64", (pathlib.Path(unzipped) / "resources").as_uri()),
        ("3", pathlib.Path(unzipped3), "x86_64-linux", str(pathlib.Path(unzipped3) / "resources") + os.sep),
    ]:
        out = work / f"fmi{version}.txt"
        done = subprocess.run([str(exe), str(unzip / "binaries" / binary / "crane.so"),
                               str(unzip / "modelDescription.xml"), resources, str(out)],
                              capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, done.stdout + done.stderr
        values[version] = {k: float(v) for k, v in (line.rsplit(" ", 1) for line in out.read_text().splitlines())}
    return values


ROWS = [("table2", f"dtau{row[1]:.2f}", row) for row in TABLE2] + [("table3", f"h{row[0]:g}", row) for row in TABLE3]


@pytest.mark.parametrize("table,name,row", ROWS, ids=[f"{t}-{n}" for t, n, _ in ROWS])
def test_c_importer_spec_row_through_fmi3(importer_values, table, name, row):
    v = importer_values["3"]
    p = f"{table}.{name}."
    h, dtau, smallest, amps, psi, t_total = row
    assert v[p + "steps"] == 5
    assert v[p + "dtau_used"] == pytest.approx(dtau, abs=1e-12)
    for k, want in enumerate(amps, start=1):
        assert v[p + f"A[{k}]"] == pytest.approx(want, abs=AMPLITUDE_TOL), f"A[{k}]"
    assert v[p + "T"] == pytest.approx(t_total, abs=T_TOL)
    assert v[p + "psi"] == pytest.approx(psi, rel=PSI_REL_TOL)
    assert v[p + "x"] == pytest.approx(D, abs=1e-9)
    assert v[p + "v"] == pytest.approx(0.0, abs=1e-9)
    assert v[p + "u_acc"] == 0.0


def test_c_importer_fmi3_states_restore_bit_for_bit_and_a_bad_parameter_is_an_error(importer_values):
    v = importer_values["3"]
    assert v["state.set_mismatches"] == 0 and v["state.deserialized_mismatches"] == 0
    assert v["bad.exit_status"] == 3 and v["bad.log_names_h"] == 1, "fmi3Error with h = 0.6 named in the log"
    assert v["bad.step_status"] == 3 and v["bad.alive"] == 1
    assert v["long.steps"] == 1e5 and v["done"] == 1


def test_c_importer_fmi3_and_fmi2_read_the_same_values_bit_for_bit(importer_values):
    """One library, one code path: every value read through fmi3* is the fmi2* one."""
    two, three = importer_values["2"], importer_values["3"]
    assert two.keys() == three.keys()
    differ = [k for k in two if two[k] != three[k]]
    assert differ == [], differ[:10]


def test_a_stop_time_before_the_move_ends_is_named_in_fmi3_terms(make_unit3):
    """A run of the default move (T ≈ 3 s, MODEL.md §7) stopped at 0.1 s: the warning names
    fmi3EnterInitializationMode's stopTime, and nothing the FMI 3.0 unit logs names an FMI 2.0
    function, here and when a fixed parameter is then set in step mode."""
    u = make_unit3()
    u.set()
    u.fmu.enterInitializationMode(startTime=0.0, stopTime=0.1)
    u.fmu.exitInitializationMode()
    assert u.get("T") > 0.1
    with pytest.raises(Exception):
        u.set(h=0.05)
    messages = [m for (_, _, m) in u.messages]
    assert any("stop time 0.1 s (fmi3EnterInitializationMode's stopTime) ends before the move does" in m
               for m in messages), messages
    assert any("set before fmi3ExitInitializationMode (call fmi3Reset to change it)" in m for m in messages), messages
    assert not [m for m in messages if "fmi2" in m]


def test_model_exchange_states_are_set_with_fmi3_set_float64_in_event_mode(unzipped3, md3):
    """FMI 3.0.2 §2.3.5 (fmi-standard #1955): in event mode fmi3SetFloat64 sets a continuous
    state (reinit = false); the derivative of θ is then the θ̇ set, exactly."""
    from fmpy.fmi3 import FMU3Model

    fmu = FMU3Model(guid=md3.instantiationToken, unzipDirectory=unzipped3, modelIdentifier="crane",
                    instanceName="me")
    fmu.instantiate(loggingOn=False)
    try:
        variables = {v.name: v.valueReference for v in md3.modelVariables}
        fmu.setInt64([variables["command"]], [3])
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        fmu.setFloat64([variables["theta_dot"]], [0.0625])
        assert fmu.getFloat64([variables["der(theta)"]]) == [0.0625]
        fmu.updateDiscreteStates()
        fmu.enterContinuousTimeMode()
        x = (ctypes.c_double * 65)()
        fmu.getContinuousStates(x, 65)
        assert x[31] == 0.0625
    finally:
        fmu.freeInstance()


def test_command_auto_names_its_choice_as_int64_as_the_fmi2_unit_does(make_unit3, make_unit):
    start = {"command": 16, "robust_h": 0.2}
    u3 = make_unit3()
    u3.initialize(**start)
    u2 = make_unit()
    u2.initialize(**start)
    used = u3.get("command_used")
    assert used == u2.get("command_used") and used not in (3, 14, 15, 16)
    assert u3.get("T") == u2.get("T") and u3.get("robust_worst") == u2.get("robust_worst") <= 5.0

"""The units through two co-simulation masters besides FMPy, both from PyPI: Ecos (ecospy 0.7.2)
and libcosim (libcosimpy 0.0.6).

Neither can set an Enumeration variable (command, decel, model, live_shaper): Ecos refuses
`set_integer("crane::command", …)` ("No int property"), warns about an enumeration in a parameter
set and runs the start value; libcosim drops the enumerations when it reads modelDescription.xml
(a warning per variable) and refuses an integer initial value for one. Reals, Integers and Strings
work in both, so a command is chosen through the String parameter `maneuver`: a script file
(`move_to(0.6, torb())`, `move_to(0.6, msic(#{ decel: "mirrored" }))`) by absolute path, or a
script shipped in the unit's resources/ by its name. The checks are SPEC facts of the run:
TORB's T = d/v_f + v_f/a_max, the MSIC rows of MODEL.md §7 (T, t_a = 5 Δτ, Ψ), m = 2n + 3 steps,
rest at d.

libcosim 0.0.6 does not load FMI 3.0 units ("Unsupported FMI version"), and libcosimpy then
passes the NULL slave to cosim_execution_add_slave, which crashes the process: that path is
skipped.
"""

import pytest
from conftest import FMU, FMU3
from spec_tables import PSI_REL_TOL, T_TOL, TABLE2, TABLE3

# both from tools/requirements.txt; ecospy's library needs Debian's libtbb12 (tools/setup.sh)
from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
from fmpy import read_model_description
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

D, V_F, A_MAX = 0.6, 0.3, 0.9  # m, m/s, m/s²: Table 1's move
TORB_T = D / V_F + V_F / A_MAX  # s, SPEC §3 (2.333 s)
STEP = 1e-3  # s, the masters' communication step
STOP = 5.0  # s, past every single move's end here
SMALLEST = TABLE2[0]  # h/W = 0.1, Δτ = 0.24 s: T = 3.19 s (mirrored deceleration)
HALF_FULL = TABLE3[1]  # h/W = 0.2, Δτ = 0.21 s: T = 3.04 s
OUTPUTS = ["x", "v", "u_acc", "T", "t_a", "psi", "dtau_used"]
UNITS = {"fmi2": FMU, "fmi3": FMU3}


@pytest.fixture
def scripts(tmp_path):
    """Maneuver scripts by absolute path: one move over d with the command named."""
    made = {}
    for name, text in [("torb", "move_to(0.6, torb())\n"),
                       ("mirrored", 'move_to(0.6, msic(#{ decel: "mirrored" }))\n')]:
        path = tmp_path / f"{name}.rhai"
        path.write_text(text)
        made[name] = str(path)
    return made


def check_rest_at_d(r):
    assert r["x"] == pytest.approx(D, abs=1e-9), "the move ends at d"
    assert r["v"] == pytest.approx(0.0, abs=1e-9)
    assert r["u_acc"] == 0.0


def check_mirrored_row(r, row):
    h, dtau, smallest, amps, psi, t_total = row
    assert r["dtau_used"] == pytest.approx(dtau, abs=1e-12)
    assert r["t_a"] == pytest.approx(5 * dtau, abs=1e-12), "m = 2n + 3 = 5 steps of Δτ"
    assert r["T"] == pytest.approx(t_total, abs=T_TOL)
    assert r["psi"] == pytest.approx(psi, rel=PSI_REL_TOL)
    check_rest_at_d(r)


# ---- Ecos ----

def ecos_run(fmu, reals=(), integers=(), strings=(), parameter_set=None, stop=STOP):
    """One run through Ecos; values are set before init (initialization mode). Returns the
    outputs at `stop`, `steps`, and the maximum of x over the run."""
    structure = EcosSimulationStructure()
    structure.add_model("crane", str(fmu))
    if parameter_set:
        structure.add_parameter_set("start", parameter_set)
    with EcosSimulation(structure=structure, step_size=STEP) as sim:
        for setter, values in [(sim.set_real, reals), (sim.set_integer, integers), (sim.set_string, strings)]:
            for name, value in dict(values).items():
                setter(f"crane::{name}", value)
        assert sim.init(parameter_set="start" if parameter_set else None), EcosLib.get_last_error()
        x_max = 0.0
        for _ in range(round(stop / STEP)):
            sim.step()
            x_max = max(x_max, sim.get_real("crane::x"))
        out = {name: sim.get_real(f"crane::{name}") for name in OUTPUTS}
        out["steps"] = sim.get_integer("crane::steps")
        out["x_max"] = x_max
        sim.terminate()
    return out


@pytest.mark.parametrize("unit", ["fmi2", "fmi3"])
def test_ecos_chooses_the_command_through_a_maneuver_script(unit, scripts):
    torb = ecos_run(UNITS[unit], strings={"maneuver": scripts["torb"]})
    assert torb["T"] == pytest.approx(TORB_T, abs=1e-9), "TORB: T = d/v_f + v_f/a_max"
    assert torb["t_a"] == pytest.approx(V_F / A_MAX, abs=1e-12), "TORB's acceleration stage is v_f/a_max"
    check_rest_at_d(torb)
    check_mirrored_row(ecos_run(UNITS[unit], strings={"maneuver": scripts["mirrored"]}), SMALLEST)


@pytest.mark.parametrize("unit", ["fmi2", "fmi3"])
def test_ecos_sets_reals_and_integers(unit, scripts):
    # a Real (h) and the String: MODEL.md §7's h/W = 0.2 row at its smallest Δτ
    check_mirrored_row(ecos_run(UNITS[unit], reals={"h": HALF_FULL[0]}, strings={"maneuver": scripts["mirrored"]}),
                       HALF_FULL)
    # an Integer: the MSIC designed on n = 2 modes takes m = 2n + 3 = 7 steps
    two = ecos_run(UNITS[unit], integers={"n_design": 2, "n_modes": 2})
    assert two["steps"] == 7
    check_rest_at_d(two)


@pytest.mark.parametrize("unit", ["fmi2", "fmi3"])
def test_ecos_cannot_set_an_enumeration_and_runs_the_start_value(unit):
    structure = EcosSimulationStructure()
    structure.add_model("crane", str(UNITS[unit]))
    with EcosSimulation(structure=structure, step_size=STEP) as sim:
        with pytest.raises(Exception, match="No int property crane::command"):
            sim.set_integer("crane::command", 1)
    # in a parameter set Ecos only warns; the run is the default MSIC, not TORB (command = 1),
    # and h from the same set took effect: the h/W = 0.2 design, its Δτ = 0.21 s
    r = ecos_run(UNITS[unit], parameter_set={"crane::command": 1, "crane::h": HALF_FULL[0]})
    assert r["dtau_used"] == pytest.approx(HALF_FULL[1], abs=1e-12)
    assert r["steps"] == 5, "the MSIC on n = 1 mode: m = 2n + 3 steps"
    check_rest_at_d(r)


@pytest.mark.parametrize("unit", ["fmi2", "fmi3"])
def test_ecos_runs_a_maneuver_shipped_in_the_resources_by_its_name(unit):
    # pick_place.rhai: move_to(0.6) + dwell(2) + set_level(0.05) + move_to(0) + dwell(1)
    r = ecos_run(UNITS[unit], reals={"h": 0.2}, strings={"maneuver": "pick_place.rhai"}, stop=12.0)
    assert r["x_max"] == pytest.approx(D, abs=1e-9)
    assert r["x"] == pytest.approx(0.0, abs=1e-9) and r["v"] == pytest.approx(0.0, abs=1e-9)
    assert r["T"] < 12.0


# ---- libcosim ----

def cosim_run(fmu, reals=(), integers=(), strings=(), stop=STOP):
    """One run through libcosim: initial values by value reference, outputs at `stop` from its
    last-value observer. Returns (outputs, {name: whether libcosim accepted the initial value},
    libcosim's variable names)."""
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(round(STEP * 1e9))  # ns
    slave = CosimLocalSlave(fmu_path=str(fmu), instance_name="crane")
    index = execution.add_local_slave(slave)
    variables = {v.name.decode(): (v.reference, CosimVariableType(v.type)) for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    accepted = {}
    for set_initial, values in [(execution.real_initial_value, reals), (execution.integer_initial_value, integers),
                                (execution.string_initial_value, strings)]:
        for name, (vr, value) in dict(values).items():
            accepted[name] = set_initial(index, vr, value)
    assert execution.simulate_until(round(stop * 1e9)), execution.status()
    refs = [variables[name][0] for name in OUTPUTS]
    out = dict(zip(OUTPUTS, observer.last_real_values(index, refs)))
    out["steps"] = observer.last_integer_values(index, [variables["steps"][0]])[0]
    return out, accepted, variables


def vr(name):
    """Value references of crane.fmu (FMI 2.0), by name, from its modelDescription.xml."""
    return {v.name: v.valueReference for v in read_model_description(str(FMU)).modelVariables}[name]


def test_libcosim_chooses_the_command_through_a_maneuver_script(scripts):
    torb, accepted, variables = cosim_run(FMU, strings={"maneuver": (vr("maneuver"), scripts["torb"])})
    assert accepted == {"maneuver": True}
    assert variables["maneuver"][1] == CosimVariableType.STRING
    assert torb["T"] == pytest.approx(TORB_T, abs=1e-9), "TORB: T = d/v_f + v_f/a_max"
    check_rest_at_d(torb)
    mirrored, _, _ = cosim_run(FMU, reals={"h": (vr("h"), HALF_FULL[0])},
                               strings={"maneuver": (vr("maneuver"), scripts["mirrored"])})
    check_mirrored_row(mirrored, HALF_FULL)


def test_libcosim_drops_the_enumerations_and_sets_integers():
    two, accepted, variables = cosim_run(FMU, integers={"n_design": (vr("n_design"), 2),
                                                        "command": (vr("command"), 1)})
    # the enumerations are not among libcosim's variables, and it refuses an initial value for one
    assert not {"command", "decel", "model", "live_shaper"} & variables.keys()
    assert accepted == {"n_design": True, "command": False}
    assert two["steps"] == 7, "the MSIC designed on n = 2 modes: m = 2n + 3 steps"
    assert two["T"] > TORB_T + 0.5, "the start value of command (msic) ran, not torb"
    check_rest_at_d(two)


def test_libcosim_runs_a_maneuver_shipped_in_the_resources_by_its_name():
    # pick_place.rhai: move_to(0.6) + dwell(2) + set_level(0.05) + move_to(0) + dwell(1); the
    # unit finds it through the resource location libcosim gives
    r, accepted, _ = cosim_run(FMU, reals={"h": (vr("h"), 0.2)},
                               strings={"maneuver": (vr("maneuver"), "pick_place.rhai")}, stop=12.0)
    assert accepted == {"h": True, "maneuver": True}
    assert r["x"] == pytest.approx(0.0, abs=1e-9), "back at 0: the script's second leg, not one move to d"
    assert r["v"] == pytest.approx(0.0, abs=1e-9)
    assert 2 * TORB_T < r["T"] < 12.0, "two moves and 3 s of dwell"


@pytest.mark.skip(reason="libcosim 0.0.6 does not load FMI 3.0 units (cosim_local_slave_create: 'Unsupported FMI "
                         "version') and libcosimpy passes the NULL slave to cosim_execution_add_slave, which "
                         "crashes the process (SIGSEGV) inside the importer")
def test_libcosim_fmi3():
    cosim_run(FMU3)

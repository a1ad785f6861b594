"""Nothing a caller passes kills or freezes the host, through FMPy's FMU2Slave: one test
per row of the robustness table that the FMI boundary answers. Each refusal raises
FMICallException (fmi2Error) with a message in the log, and the Python process lives on.
A hang would fail the run: faulthandler ends the process after a generous bound."""

import faulthandler
import math
import os
import shutil
import struct
import subprocess
import tempfile

import pytest
from fmpy.fmi1 import FMICallException

from conftest import ROOT

# A bound on one test far above what it needs: only a hang reaches it.
HANG_S = 120
MAX_STEP_SIZE = 1000.0  # the unit's longest communication step [s]
MAX_MESSAGE_BYTES = 4096


@pytest.fixture(autouse=True)
def no_hang():
    faulthandler.dump_traceback_later(HANG_S, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()


@pytest.mark.parametrize(
    "t, h",
    [(math.inf, 1e-3), (-math.inf, 1e-3), (math.nan, 1e-3), (0.0, math.inf), (0.0, -math.inf), (0.0, math.nan)],
)
def test_row4_do_step_with_a_non_finite_point_or_step_is_refused(make_unit, t, h):
    u = make_unit()
    u.initialize()
    with pytest.raises(FMICallException):
        u.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    assert "finite" in u.log_text()
    # the instance is in the error state: a good step is refused too, until a reset
    with pytest.raises(FMICallException):
        u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    u.fmu.reset()
    u.initialize()
    u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)


@pytest.mark.parametrize(
    "kwargs",
    [dict(startTime=math.inf), dict(startTime=math.nan), dict(stopTime=math.inf), dict(tolerance=math.nan)],
)
def test_row4_setup_experiment_refuses_non_finite_times(make_unit, kwargs):
    u = make_unit()
    with pytest.raises(FMICallException):
        u.fmu.setupExperiment(**kwargs)
    assert "is not allowed" in u.log_text()


def test_row12_a_step_that_does_not_advance_time_is_refused(make_unit):
    u = make_unit()
    u.fmu.setupExperiment(startTime=1e8)
    u.fmu.enterInitializationMode()
    u.fmu.exitInitializationMode()
    assert 1e8 + 1e-9 == 1e8
    with pytest.raises(FMICallException):
        u.fmu.doStep(currentCommunicationPoint=1e8, communicationStepSize=1e-9)
    text = u.log_text()
    # t, h and the resolution of f64 at 1e8 (2^-26 s = 1.4901161193847656e-8 s), which the
    # unit's messages show to 6 significant digits
    assert "t = 100000000 s" in text and "h = 1e-9 s" in text, text
    assert f"{2.0**-26:.6g}".replace("e-08", "e-8") + " s" in text, text


def test_row12_a_step_longer_than_the_maximum_is_refused_up_front(make_unit):
    u = make_unit()
    u.initialize()
    with pytest.raises(FMICallException):
        u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e300)
    assert f"at most {MAX_STEP_SIZE:g} s" in u.log_text()


def stepped_blob(u, t_end=0.625):
    u.initialize()
    u.step_to(t_end, h=0.125)
    return u.fmu.serializeFMUstate(u.fmu.getFMUstate())


def test_row9_a_state_with_an_edited_huge_time_is_refused(make_unit):
    a = make_unit("a")
    blob = stepped_blob(a)
    # the time 0.625 s is stored twice, as 8 bytes each: the instance's and the simulation's
    t = struct.pack("<d", 0.625)
    assert blob.count(t) == 2
    huge = struct.pack("<d", 1e300)
    b = make_unit("b")
    for edited in [blob.replace(t, huge, 1), blob.replace(t, huge)]:
        with pytest.raises(FMICallException):
            b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(edited))
        assert "1e300" in b.log_text()
        b.fmu.reset()


def test_row9_truncated_and_random_blobs_are_refused(make_unit):
    a = make_unit("a")
    blob = stepped_blob(a)
    b = make_unit("b")
    for edited in [blob[: len(blob) // 2], blob[:-1], blob + b"\0", os.urandom(len(blob)), b"{}"]:
        with pytest.raises(FMICallException):
            b.fmu.deSerializeFMUstate(edited)
    # the untouched blob still restores
    b.fmu.reset()
    b.initialize()
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))


def test_row9_a_state_edited_to_name_another_script_is_refused_without_opening_it(make_unit):
    d = tempfile.mkdtemp(prefix="crane_row9_")
    try:
        shutil.copy(ROOT / "scripts" / "pick_place.rhai", os.path.join(d, "a.rhai"))
        # a FIFO: opening it to read would block for ever (no writer comes)
        subprocess.run(["mkfifo", os.path.join(d, "b.rhai")], check=True)
        a = make_unit("a")
        a.fmu.setupExperiment(startTime=0.0)
        a.set(h=0.2, maneuver=os.path.join(d, "a.rhai"))
        a.fmu.enterInitializationMode()
        a.fmu.exitInitializationMode()
        a.step_to(0.5, h=0.1)
        blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
        edited = blob.replace(b"a.rhai", b"b.rhai")
        assert edited != blob
        state = a.fmu.deSerializeFMUstate(edited)
        with pytest.raises(FMICallException):
            a.fmu.setFMUstate(state)
        assert "never runs a script" in a.log_text()
        # the unedited state goes back into the instance that ran the script
        a.fmu.setFMUstate(a.fmu.deSerializeFMUstate(blob))
        # a fresh instance (created last: FMPy's logger proxy serves the newest instance)
        b = make_unit("b")
        state = b.fmu.deSerializeFMUstate(edited)
        with pytest.raises(FMICallException):
            b.fmu.setFMUstate(state)
        assert "never runs a script" in b.log_text()
    finally:
        shutil.rmtree(d, ignore_errors=True)


def test_row10_values_accepted_before_initialization_round_trip(make_unit):
    a = make_unit("a")
    a.fmu.setupExperiment(startTime=0.0)
    a.set(h=math.nan, W=math.inf, model=3, sine_terms=65)
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    b = make_unit("b")
    state = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(state)
    assert b.fmu.serializeFMUstate(state) == blob
    b.fmu.enterInitializationMode()
    assert math.isnan(b.get("h")) and b.get("W") == math.inf
    assert b.get("model") == 3 and b.get("sine_terms") == 65
    with pytest.raises(FMICallException):
        b.fmu.exitInitializationMode()


def test_row11_a_10_mb_maneuver_gives_a_short_message(make_unit):
    u = make_unit()
    with pytest.raises(FMICallException):
        u.set(maneuver="m" * 10_000_000)
    assert "10000000 bytes" in u.log_text()
    assert all(len(m.encode()) <= MAX_MESSAGE_BYTES for _, _, m in u.messages)


def test_row11_messages_of_a_long_named_instance_are_bounded(make_unit):
    u = make_unit("n" * 1_000_000)
    u.fmu.setupExperiment(startTime=0.0)
    u.set(maneuver="/nonexistent/" + "p" * 4000)
    u.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        u.fmu.exitInitializationMode()
    assert u.messages
    assert all(len(m.encode()) <= MAX_MESSAGE_BYTES for _, _, m in u.messages)

"""Fixtures for testing crane.fmu from the outside, through FMPy.

The FMU is the packaged unit (`target/fmu/crane.fmu`, or the path in the
environment variable CRANE_FMU). It is loaded exactly as a user's importer
would: FMPy's `simulate_fmu` for whole runs, `FMU2Slave` where a test needs
the calls one by one (state save/restore, logging, several instances).
"""

import ctypes
import os
import pathlib
import shutil
import tempfile

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = pathlib.Path(os.environ.get("CRANE_FMU", ROOT / "target" / "fmu" / "crane.fmu"))
# the FMI 3.0 unit `crane fmu` writes beside it (or the path in CRANE_FMU3)
FMU3 = pathlib.Path(os.environ.get("CRANE_FMU3", FMU.with_name(FMU.stem + "-fmi3.fmu")))

# Enumeration items of the unit (FMI 2.0 sets enumerations as Integers).
COMMAND = {
    "torb": 1,
    "msic": 2,
    "external": 3,
    "sine": 4,
    "zvmm": 5,
    "tozv": 6,
    "zv": 7,
    "zvd": 8,
    "zvdd": 9,
    "ei": 10,
    "ei2": 11,
    "mzv": 12,
    "robust": 13,
    "target": 14,
    "joystick": 15,
    "auto": 16,
}
DECEL = {"negated": 1, "mirrored": 2}
MODEL = {"nonlinear": 1, "linear": 2}


@pytest.fixture(scope="session")
def fmu_path():
    if not FMU.is_file():
        pytest.fail(f"{FMU} does not exist: package it with `cargo run --release --bin crane -- fmu`")
    return str(FMU)


@pytest.fixture(scope="session")
def fmu3_path():
    if not FMU3.is_file():
        pytest.fail(f"{FMU3} does not exist: package it with `cargo run --release --bin crane -- fmu`")
    return str(FMU3)


@pytest.fixture(params=["fmi2", "fmi3"])
def unit_path(request, fmu_path, fmu3_path):
    """crane.fmu (FMI 2.0) and crane-fmi3.fmu (FMI 3.0), for the tests both must pass."""
    return fmu_path if request.param == "fmi2" else fmu3_path


@pytest.fixture(scope="session")
def model_description(fmu_path):
    return read_model_description(fmu_path)


@pytest.fixture(scope="session")
def unzipped(fmu_path):
    d = extract(fmu_path, unzipdir=tempfile.mkdtemp(prefix="crane_fmu_"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def simulate(fmu_path, start_values=None, stop_time=None, output_interval=1e-3, output=None):
    """One run through FMPy's own driver; returns the recorded structured array."""
    return simulate_fmu(
        fmu_path,
        start_values=start_values or {},
        stop_time=stop_time,
        output_interval=output_interval,
        output=output,
    )


# FMPy's logger proxy (fmpy.logging.addLoggerProxy) keeps ONE target for the whole process:
# the logger of the callbacks it was last added to. Once a Unit below has added its own, the
# runs of `simulate_fmu` without a logger reach that Unit's logger too, after the Unit is gone;
# the unit sends warnings with debug logging off (a stop time before the move's end), so the
# loggers are kept alive for the session instead of being freed under the proxy.
_LOGGERS = []

_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


class Callbacks:
    """FMI 2 callbacks whose logger appends (status, category, message) to `messages`; the
    logger lives for the session (_LOGGERS), the rest as long as this object."""

    def __init__(self, messages):
        def logger(env, instance, status, category, message):
            messages.append((status, category.decode(), message.decode()))

        self.struct = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(logger)
        _LOGGERS.append(self._logger)
        self._alloc = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
        self._free = fmi2CallbackFreeMemoryTYPE(_libc.free)
        self.struct.logger = self._logger
        self.struct.allocateMemory = self._alloc
        self.struct.freeMemory = self._free
        addLoggerProxy(ctypes.byref(self.struct))


class Unit:
    """One instance of the FMU driven call by call, with its log captured."""

    def __init__(self, unzipped, model_description, name="crane"):
        md = model_description
        self.md = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.messages = []
        self._callbacks = Callbacks(self.messages)
        self.callbacks = self._callbacks.struct
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipped,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=True)
        self.time = 0.0
        self.freed = False

    def vr(self, name):
        return self.variables[name].valueReference

    def set(self, **values):
        for name, value in values.items():
            v = self.variables[name]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                self.fmu.setString([v.valueReference], [str(value)])

    def get(self, name):
        v = self.variables[name]
        if v.type == "Real":
            return self.fmu.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.fmu.getInteger([v.valueReference])[0]
        if v.type == "Boolean":
            return self.fmu.getBoolean([v.valueReference])[0]
        return self.fmu.getString([v.valueReference])[0]

    def initialize(self, **start_values):
        self.fmu.setupExperiment(startTime=0.0)
        self.set(**start_values)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def step_to(self, t_end, h=1e-3):
        """Steps at communication points k·h (as FMPy computes them) up to t_end."""
        k = round(self.time / h)
        while self.time < t_end - 1e-12:
            t_next = min((k + 1) * h, t_end)
            self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=t_next - self.time)
            self.time = t_next
            k += 1

    def log_text(self):
        return "\n".join(m for _, _, m in self.messages)

    def free(self):
        if not self.freed:
            self.freed = True
            self.fmu.freeInstance()


@pytest.fixture
def make_unit(unzipped, model_description):
    units = []

    def make(name="crane"):
        u = Unit(unzipped, model_description, name)
        units.append(u)
        return u

    yield make
    for u in units:
        u.free()

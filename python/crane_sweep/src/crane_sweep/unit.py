"""The worker side: the unit extracted once per worker, one FMU instance per worker
thread, reused for every case with fmi2Reset (no load/unload per run: a library
loaded and unloaded per run leaks what it keeps in statics, and costs time).

`CaseRunner` is the plain loop over cases; `UnitPlugin` is the Dask worker plugin
that carries the FMU file to each worker once and keeps the runners.
"""

from __future__ import annotations

import ctypes
import math
import shutil
import tempfile
import threading
import zipfile
from pathlib import Path

from distributed import WorkerPlugin, get_worker
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

from .grid import MAX_STEPS_PER_CASE, Output, Variable

_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]

_STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


def communication_points(stop: float, step: float) -> list[float]:
    """t_k = k·step (never accumulated) up to `stop`, which is always the last point
    (a shorter last step when `stop` is not a multiple of `step`)."""
    n = max(1, math.ceil(stop / step - 1e-9))
    if n > MAX_STEPS_PER_CASE:
        raise ValueError(f"stop time {stop} s / step {step} s = {n} steps, more than {MAX_STEPS_PER_CASE}")
    points = [min(k * step, stop) for k in range(1, n + 1)]
    points[-1] = stop
    return points


class CaseRunner:
    """One FMU instance (instantiated once) that runs cases one after another."""

    def __init__(self, unzipped: str | Path, name: str = "crane-sweep"):
        md = read_model_description(str(Path(unzipped) / "modelDescription.xml"))
        self.messages: list[tuple[int, str]] = []

        def logger(env, instance, status, category, message):
            self.messages.append((status, message.decode(errors="replace")))

        # The callbacks must outlive the instance: keep them on self.
        self._callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(logger)
        self._alloc = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
        self._free = fmi2CallbackFreeMemoryTYPE(_libc.free)
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = self._alloc
        self._callbacks.freeMemory = self._free
        addLoggerProxy(ctypes.byref(self._callbacks))
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=str(unzipped),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=False)
        self.fresh = True
        self.cases_run = 0

    def close(self):
        self.fmu.freeInstance()

    def _set(self, var: Variable, value):
        f = self.fmu
        if var.type == "Real":
            f.setReal([var.vr], [float(value)])
        elif var.type == "Integer":
            f.setInteger([var.vr], [int(value)])
        elif var.type == "Enumeration":
            f.setInteger([var.vr], [var.items[value]])
        elif var.type == "Boolean":
            f.setBoolean([var.vr], [bool(value)])
        else:
            f.setString([var.vr], [str(value)])

    def run(self, values: dict, variables: dict[str, Variable], outputs: list[Output], stop_time, step: float):
        """Runs one case; returns (output values by column, error message or "")."""
        f = self.fmu
        self.messages.clear()
        t = 0.0
        try:
            # A fresh instance needs no reset; every later case starts with one, also after
            # a case that failed (fmi2Reset is allowed in every state of the unit).
            if not self.fresh:
                f.reset()
            self.fresh = False
            self.cases_run += 1
            f.setupExperiment(startTime=0.0)
            for name, value in values.items():
                self._set(variables[name], value)
            f.enterInitializationMode()
            f.exitInitializationMode()
            stop = f.getReal([variables["T"].vr])[0] if stop_time == "T" else stop_time
            if not (math.isfinite(stop) and stop > 0):
                return {}, f"stop time T = {stop} s: the command has no duration to run to"
            reals = [o for o in outputs if o.variable.type == "Real"]
            ints = [o for o in outputs if o.variable.type != "Real"]
            sampled_r = [o for o in reals if o.reducer]
            sampled_i = [o for o in ints if o.reducer]
            acc = {o.column: None for o in outputs if o.reducer}

            def sample():
                vals = list(zip(sampled_r, f.getReal([o.variable.vr for o in sampled_r]))) if sampled_r else []
                if sampled_i:
                    vals += list(zip(sampled_i, f.getInteger([o.variable.vr for o in sampled_i])))
                for o, v in vals:
                    x = abs(v) if o.reducer == "max_abs" else v
                    old = acc[o.column]
                    if old is None or (x < old if o.reducer == "min" else x > old):
                        acc[o.column] = x

            sample()
            for tn in communication_points(stop, step):
                f.doStep(currentCommunicationPoint=t, communicationStepSize=tn - t)
                t = tn
                if acc:
                    sample()
            result = {}
            ends_r = [o for o in reals if not o.reducer]
            ends_i = [o for o in ints if not o.reducer]
            if ends_r:
                result.update({o.column: v for o, v in zip(ends_r, f.getReal([o.variable.vr for o in ends_r]))})
            if ends_i:
                result.update(
                    {o.column: float(v) for o, v in zip(ends_i, f.getInteger([o.variable.vr for o in ends_i]))}
                )
            result.update({k: float(v) for k, v in acc.items()})
            return result, ""
        except FMICallException as e:
            logged = "; ".join(m for s, m in self.messages if s >= 2) or "; ".join(m for _, m in self.messages)
            where = f" at t = {t} s" if e.function == "fmi2DoStep" else ""
            return {}, f"{e.function} failed{where}: {logged or 'the unit logged no message'}"
        except Exception as e:  # noqa: BLE001 -- one case's failure must never stop the sweep
            return {}, f"{type(e).__name__}: {e}"


class UnitPlugin(WorkerPlugin):
    """Carries the FMU file to each worker once (as this plugin's payload), extracts it
    once into the worker's local directory, and keeps one `CaseRunner` per thread."""

    def __init__(self, fmu_bytes: bytes, guid: str):
        self.fmu_bytes = fmu_bytes
        self.guid = guid
        self.name = f"crane-sweep-{guid}"

    def setup(self, worker):
        base = Path(worker.local_directory) if worker is not None else Path(tempfile.gettempdir())
        self.dir = Path(tempfile.mkdtemp(prefix="crane-unit-", dir=base))
        archive = self.dir / "crane.fmu"
        archive.write_bytes(self.fmu_bytes)
        self.fmu_bytes = b""  # the worker keeps the extracted unit, not the archive in memory
        with zipfile.ZipFile(archive) as z:
            z.extractall(self.dir / "unit")
        self.local = threading.local()
        self.runners = []
        self.lock = threading.Lock()

    def runner(self) -> CaseRunner:
        r = getattr(self.local, "runner", None)
        if r is None:
            r = CaseRunner(self.dir / "unit", name=f"{threading.current_thread().name}")
            self.local.runner = r
            with self.lock:
                self.runners.append(r)
        return r

    def teardown(self, worker):
        for r in self.runners:
            try:
                r.close()
            except Exception:  # noqa: BLE001 -- the worker is going away; nothing to report to
                pass
        shutil.rmtree(self.dir, ignore_errors=True)


def run_batch(plugin_name: str, cases: list[tuple[int, str, dict]], variables, outputs, stop_time, step):
    """A Dask task: the cases of one batch on this worker's instance. Returns one row
    (dict) per case, with `error` empty when the case ran."""
    runner = get_worker().plugins[plugin_name].runner()
    rows = []
    for index, key, values in cases:
        result, error = runner.run(values, variables, outputs, stop_time, step)
        rows.append({"case": key, "index": index, **values, **result, "error": error})
    return rows

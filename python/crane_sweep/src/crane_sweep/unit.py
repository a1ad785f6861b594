"""The worker side: the unit extracted once per worker, one FMU instance per worker
thread, reused for every case with fmi2Reset (no load/unload per run: a library
loaded and unloaded per run leaks what it keeps in statics, and costs time).

`CaseRunner` is the plain loop over cases; `UnitPlugin` is the Dask worker plugin
that carries the FMU file to each worker once and keeps the runners.
"""

from __future__ import annotations

import bisect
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
        """Runs one case; returns (output values by column, the fixed columns `residual`,
        `arrived`, `status`, `error` and `message`).

        The move's end t = T is a communication point whenever it falls before the stop
        time: `residual` is vib_amp there (MODEL.md §6: the amplitude at the end of the
        command). A run whose stop time comes before the move's end, or that still moves
        at its stop time, has `arrived` false and no residual (null): its vib_amp at the
        stop time is mid-move. `message` holds every warning and error the unit logged."""
        f = self.fmu
        self.messages.clear()
        t = 0.0
        fixed = {"residual": None, "arrived": None, "status": "failed", "error": "", "message": ""}
        try:
            # A fresh instance needs no reset; every later case starts with one, also after
            # a case that failed (fmi2Reset is allowed in every state of the unit).
            if not self.fresh:
                f.reset()
            self.fresh = False
            self.cases_run += 1
            # a stop time given to the unit lets it warn when the move ends after it
            f.setupExperiment(startTime=0.0, stopTime=None if stop_time == "T" else float(stop_time))
            for name, value in values.items():
                self._set(variables[name], value)
            f.enterInitializationMode()
            f.exitInitializationMode()
            duration = f.getReal([variables["T"].vr])[0]
            stop = duration if stop_time == "T" else stop_time
            if not (math.isfinite(stop) and stop > 0):
                return {}, {**fixed, "error": f"stop time T = {stop} s: the command has no duration to run to",
                            "message": self._logged(1)}
            points = communication_points(stop, step)
            # the communication point at which vib_amp is the residual: the move's end
            # (none for a command without a designed end, T = 0, or one past the stop time)
            end = _move_end_point(points, duration) if 0 < duration <= stop else None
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

            residual = None
            sample()
            for tn in points:
                f.doStep(currentCommunicationPoint=t, communicationStepSize=tn - t)
                t = tn
                if acc:
                    sample()
                if tn == end:
                    residual = f.getReal([variables["vib_amp"].vr])[0]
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
            # `moving` (if the unit declares it) covers what T cannot: a target re-planned
            # past T, an external or joystick command still moving at the stop time
            moving = "moving" in variables and bool(f.getBoolean([variables["moving"].vr])[0])
            arrived = duration <= stop and not moving
            message = self._logged(1)
            if not arrived and not message:
                why = f"its move ends at T = {duration:.6g} s" if duration > stop else "the jib still moves there"
                message = (f"the run stopped at {stop:.6g} s, before its move ended ({why}): its vib_amp is "
                           "mid-move, not the residual")
            return result, {**fixed, "residual": residual if arrived else None, "arrived": arrived,
                            "status": "ok", "message": message}
        except FMICallException as e:
            logged = self._logged(2) or self._logged(0)
            where = f" at t = {t} s" if e.function == "fmi2DoStep" else ""
            error = f"{e.function} failed{where}: {logged or 'the unit logged no message'}"
            return {}, {**fixed, "error": error, "message": self._logged(1)}
        except Exception as e:  # noqa: BLE001 -- one case's failure must never stop the sweep
            return {}, {**fixed, "error": f"{type(e).__name__}: {e}", "message": self._logged(1)}

    def _logged(self, level: int) -> str:
        """The messages the unit logged with a status of at least `level` (1: warnings and
        errors), each once, in the order logged."""
        return "; ".join(dict.fromkeys(m for s, m in self.messages if s >= level))


def _move_end_point(points: list[float], end: float) -> float:
    """Makes the move's end `end` one of the communication `points` (increasing, the last
    the stop time, end <= stop) and returns the point standing for it. A point within
    1e-9 s of it is moved onto it rather than a step of 1e-15 s made; when that point is
    the stop time, the stop time stands for it."""
    if end in points:
        return end
    tol = 1e-9 * max(1.0, end)
    i = bisect.bisect_left(points, end)  # points[i - 1] < end < points[i]
    near = [j for j in (i - 1, i) if 0 <= j < len(points) and abs(points[j] - end) <= tol]
    if near:
        j = min(near, key=lambda j: abs(points[j] - end))
        if j == len(points) - 1:
            return points[j]
        before = points[j - 1] if j > 0 else 0.0
        if before + tol < end < points[j + 1] - tol:
            points[j] = end
            return end
    points.insert(i, end)
    return end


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
    (dict) per case, with `status` "ok" and `error` empty when the case ran."""
    runner = get_worker().plugins[plugin_name].runner()
    rows = []
    for index, key, values in cases:
        result, fixed = runner.run(values, variables, outputs, stop_time, step)
        rows.append({"case": key, "index": index, **values, **result, **fixed})
    return rows

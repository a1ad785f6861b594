"""Runs a grid on Dask: a LocalCluster of worker processes on this machine by default,
or an existing cluster given by its scheduler's address. Batches of cases are tasks;
each finished batch is written to the results directory as it arrives, and the unit's
warnings for its cases are printed (the first `MAX_PRINTED`; all are in the results'
`message` column)."""

from __future__ import annotations

import logging
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from distributed import Client, LocalCluster, as_completed
from tqdm import tqdm

from .grid import REQUIRED_VARIABLES, Grid
from .store import ResultStore
from .unit import UnitPlugin, run_batch

# Tasks in flight per worker thread: enough to keep every worker busy while the
# client writes, few enough that a stopped sweep loses little.
_IN_FLIGHT_PER_THREAD = 4
# Cases whose messages are printed as they arrive: a grid that warns on every case
# (a stop time before every move's end) must not bury the terminal; the rest are in
# the `message` column.
MAX_PRINTED = 20


@dataclass
class SweepSummary:
    """What one call of `run_sweep` did."""

    cases: int  # in the grid
    skipped: int  # already in the results directory
    ran: int  # now
    failed: int  # of those run now, with an error message
    seconds: float  # wall time of the cases run now (cluster start excluded)
    workers: int
    # every failed case in the results (run now or before): key, index, start values, error
    failures: list[dict] = field(default_factory=list)
    # cases in the results whose move did not end by the stop time (no residual)
    not_arrived: int = 0
    results: Path | None = None  # where the results are (a CSV once it is complete)

    @property
    def cases_per_second(self) -> float:
        return self.ran / self.seconds if self.seconds > 0 else float("nan")


def default_batch_size(n_cases: int, threads: int) -> int:
    """About 8 batches per worker thread, 1..200 cases each: the results land often and
    the per-task overhead of Dask (milliseconds) stays small against a batch's runs."""
    return max(1, min(200, math.ceil(n_cases / (8 * max(1, threads)))))


def run_sweep(
    grid: Grid,
    fmu: str | Path,
    out: str | Path,
    scheduler: str | None = None,
    n_workers: int | None = None,
    batch_size: int | None = None,
    progress: bool = True,
) -> SweepSummary:
    """Runs every case of `grid` not yet in `out` and writes the results there.

    With `scheduler` (e.g. "tcp://10.0.0.5:8786") the cases run on that cluster;
    without, on a LocalCluster of `n_workers` processes (default: the machine's cores),
    one thread each."""
    store = ResultStore(out, grid)
    stored = store.done_rows()
    done = {r["case"] for r in stored}
    todo = [c for c in grid.cases() if c.key not in done]
    seen = set()
    unique = []
    for c in todo:  # the same start values twice in a grid are one case
        if c.key not in seen:
            seen.add(c.key)
            unique.append(c)
    todo = unique
    total = len(todo) + len(done)
    if not todo:
        return _summary(total, len(done), 0, 0, 0.0, 0, stored, store)

    fmu_bytes = Path(fmu).read_bytes()
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=n_workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.WARNING,
        )
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout="30s")
    try:
        plugin = UnitPlugin(fmu_bytes, grid.guid)
        client.register_plugin(plugin, name=plugin.name)
        threads = sum(client.nthreads().values()) or 1
        workers = len(client.nthreads())
        size = batch_size or default_batch_size(len(todo), threads)
        batches = [todo[i : i + size] for i in range(0, len(todo), size)]
        read = set(REQUIRED_VARIABLES) | ({"moving"} & set(grid.variables))
        variables = {n: grid.variables[n] for n in set(grid.names) | read}
        common = client.scatter([variables, grid.outputs], broadcast=True)
        bar = tqdm(
            total=total,
            initial=len(done),
            unit="case",
            desc="crane-sweep",
            # a bar only on a terminal: in a log or a pipe its redraws are noise
            disable=not progress or not sys.stderr.isatty(),
            file=sys.stderr,
            smoothing=0.1,
        )
        started = time.perf_counter()
        ran = failed = printed = 0
        new_rows = []

        batch_of = {}

        def submit(batch):
            payload = [(c.index, c.key, c.values) for c in batch]
            future = client.submit(
                run_batch, plugin.name, payload, common[0], common[1], grid.stop_time, grid.step, pure=False
            )
            batch_of[future.key] = batch
            return future

        keep = ["case", "index", *grid.names, "arrived", "status", "error"]
        pending = iter(batches)
        in_flight = [submit(b) for _, b in zip(range(_IN_FLIGHT_PER_THREAD * threads), pending)]
        queue = as_completed(in_flight)
        for future in queue:
            batch = batch_of.pop(future.key)
            try:
                rows = future.result()
            except Exception as e:  # noqa: BLE001 -- a batch whose worker died (the unit crashed it)
                # is recorded case by case like any failure; the sweep goes on
                msg = f"the task of this case's batch failed ({type(e).__name__}: {e})"
                rows = [
                    {"case": c.key, "index": c.index, **c.values, "status": "failed", "error": msg, "message": ""}
                    for c in batch
                ]
            store.write(rows)
            ran += len(rows)
            failed += sum(1 for r in rows if r["status"] != "ok")
            new_rows += [{k: r.get(k) for k in keep} for r in rows]
            # the unit's warnings for cases that ran reach the user now; failed cases are
            # listed in the summary
            for r in rows:
                if r["status"] == "ok" and r["message"]:
                    printed += 1
                    if printed <= MAX_PRINTED:
                        bar.write(f"crane-sweep: {describe(r, grid.names)}: {r['message']}", file=sys.stderr)
                    elif printed == MAX_PRINTED + 1:
                        bar.write(f"crane-sweep: more messages from the unit: see the message column of {out}",
                                  file=sys.stderr)
            bar.update(len(rows))
            bar.set_postfix(failed=failed, refresh=False)
            nxt = next(pending, None)
            if nxt is not None:
                queue.add(submit(nxt))
            future.release()
        bar.close()
        seconds = time.perf_counter() - started
        return _summary(total, len(done), ran, failed, seconds, workers, stored + new_rows, store)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def describe(row: dict, names: list[str]) -> str:
    """A case as a person finds it in the grid: its index and start values."""
    values = ", ".join(f"{n} = {row[n]}" for n in names)
    return f"case {row['index']} ({values})" if values else f"case {row['index']}"


def _summary(total, skipped, ran, failed, seconds, workers, rows, store) -> SweepSummary:
    """The summary over every row in the results; a CSV output is written now that all
    cases are in."""
    failures = sorted((r for r in rows if r["status"] != "ok"), key=lambda r: r["index"])
    not_arrived = sum(1 for r in rows if r["status"] == "ok" and r["arrived"] is False)
    results = store.finish()
    return SweepSummary(total, skipped, ran, failed, seconds, workers, failures, not_arrived, results)

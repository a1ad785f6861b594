"""`crane-sweep GRID.toml --fmu crane.fmu --out results.parquet|results.csv [--scheduler tcp://HOST:8786]`
runs a sweep; `crane-sweep plot residual|map RESULTS ...` draws its pictures.

Exit status: 0 when every case of the grid ran, 1 when any case in the results failed
(they are listed, with the unit's messages), 2 for a grid, unit or output that cannot be
used, 130 when stopped (the finished batches are kept)."""

from __future__ import annotations

import argparse
import sys

from .grid import GridError, load_grid
from .store import PARTS_SUFFIX, StoreError, output_kind

# failed cases listed in the summary; the rest are the rows with status "failed"
MAX_LISTED = 20


def _sweep_parser():
    p = argparse.ArgumentParser(
        prog="crane-sweep",
        description="Run a parameter sweep of crane.fmu on Dask; results stream into a Parquet directory "
        "(or a CSV file, written when the sweep is complete). `crane-sweep plot --help` for the pictures.",
        epilog="Exit status: 0 when every case ran, 1 when any case failed (listed with its message), "
        "2 for a grid, unit or --out that cannot be used, 130 when stopped.",
    )
    p.add_argument("grid", help="the grid file (TOML: [start] values, [run] stop_time, step, outputs)")
    p.add_argument("--fmu", required=True, help="the unit, e.g. target/fmu/crane.fmu")
    p.add_argument(
        "--out",
        required=True,
        help="results: NAME.parquet (a Parquet dataset directory; a stopped or extended grid runs only the "
        "missing cases) or NAME.csv (the same columns, written once when every case is in; a stopped sweep "
        f"continues from NAME.csv{PARTS_SUFFIX}/)",
    )
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster here)")
    p.add_argument("--workers", type=int, help="LocalCluster worker processes (default: the machine's cores)")
    p.add_argument("--batch-size", type=int, help="cases per task (default: about 8 tasks per worker thread)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "plot":
        from .plot import main as plot_main

        return plot_main(argv[1:])
    args = _sweep_parser().parse_args(argv)
    for name in ("workers", "batch_size"):
        v = getattr(args, name)
        if v is not None and v < 1:
            print(f"crane-sweep: --{name.replace('_', '-')} = {v}: it must be at least 1", file=sys.stderr)
            return 2
    from .sweep import describe, run_sweep

    try:
        output_kind(args.out)
        grid = load_grid(args.grid, args.fmu)
        s = run_sweep(grid, args.fmu, args.out, args.scheduler, args.workers, args.batch_size, not args.no_progress)
    except (GridError, StoreError, OSError) as e:
        print(f"crane-sweep: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        where = args.out + (PARTS_SUFFIX if output_kind(args.out) == ".csv" else "")
        print(f"crane-sweep: stopped; the finished batches are in {where}, run again to go on", file=sys.stderr)
        return 130
    rate = f", {s.cases_per_second:.1f} cases/s on {s.workers} worker(s)" if s.ran else ""
    print(
        f"{s.cases} cases: {s.ran} run now ({s.failed} failed), {s.skipped} already in {args.out}"
        f"{rate}",
        file=sys.stderr,
    )
    if s.not_arrived:
        print(
            f"{s.not_arrived} case(s) did not arrive: the stop time came before the move ended, so their "
            "residual is null and their vib_amp is mid-move (arrived = false, message says why)",
            file=sys.stderr,
        )
    if s.failures:
        print(f"{len(s.failures)} case(s) failed:", file=sys.stderr)
        for r in s.failures[:MAX_LISTED]:
            print(f"  {describe(r, grid.names)}: {r['error']}", file=sys.stderr)
        if len(s.failures) > MAX_LISTED:
            print(f"  ... and {len(s.failures) - MAX_LISTED} more: the rows of {s.results} with status failed",
                  file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

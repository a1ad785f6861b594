"""Parameter sweeps of the crane unit (crane.fmu) on a Dask cluster.

A grid (TOML) names start values and their ranges, the outputs to keep, the stop
time and the communication step; every case of the grid runs on a Dask worker
through FMPy, one reused FMU instance per worker thread (fmi2Reset between the
cases), and the results stream into a Parquet dataset directory, one file per
finished batch, so a stopped sweep keeps what it did and a restarted one skips it
(or into a CSV file, written once every case is in).

    from crane_sweep import load_grid, run_sweep, read_results
    grid = load_grid("grid.toml", "target/fmu/crane.fmu")
    summary = run_sweep(grid, "target/fmu/crane.fmu", "results.parquet", n_workers=2)
    table = read_results("results.parquet")
"""

from .grid import Case, Grid, GridError, Output, load_grid, parse_grid
from .store import ResultStore, StoreError, read_results
from .sweep import SweepSummary, run_sweep

__all__ = [
    "Case",
    "Grid",
    "GridError",
    "Output",
    "ResultStore",
    "StoreError",
    "SweepSummary",
    "load_grid",
    "parse_grid",
    "read_results",
    "run_sweep",
]

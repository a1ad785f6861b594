"""Results as a Parquet dataset directory (`results.parquet/`): one file per finished
batch, written under a dot-name and renamed into place, so every file in the
directory is complete and readable at any moment.

A CSV output (`results.csv`) streams its batches the same way into the working
directory `results.csv.parts/`; when every case of the grid is in, the CSV (the same
columns) is written under a dot-name beside it, renamed into place and the working
directory removed. A stopped CSV sweep leaves only the working directory, and the same
command continues from it; an existing CSV is a finished sweep and is never
overwritten or extended.

A single growing file with pyarrow's ParquetWriter would be unreadable until it is
closed (its footer comes last): a sweep killed halfway would lose everything. With
one file per batch a killed sweep keeps every batch that finished, and a restart
reads their case keys and runs only the rest. `_sweep.json` holds the run settings
and the unit's GUID; a restart with other settings is refused instead of mixing
results of different runs in one table.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import uuid
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pcsv
import pyarrow.parquet as pq

from .grid import FIXED_COLUMNS, Grid

MANIFEST = "_sweep.json"
# what --out may name, by its extension
OUTPUT_KINDS = {".parquet": "a Parquet dataset directory", ".csv": "a CSV file"}
# the working directory of a CSV output, beside it
PARTS_SUFFIX = ".parts"
_ARROW = {"Real": pa.float64(), "Integer": pa.int64(), "Enumeration": pa.string(), "Boolean": pa.bool_()}


class StoreError(RuntimeError):
    """A results directory that cannot be used for this grid."""


def output_kind(path: str | Path) -> str:
    """The extension of an output path, ".parquet" or ".csv"; any other is refused."""
    suffix = Path(path).suffix.lower()
    if suffix not in OUTPUT_KINDS:
        allowed = ", ".join(f"{k} ({v})" for k, v in OUTPUT_KINDS.items())
        raise StoreError(f"--out {path}: {suffix or 'no extension'} is not a results format; allowed are {allowed}")
    return suffix


def schema(grid: Grid) -> pa.Schema:
    """The table's columns: case key, grid index, a column per start value, a column per
    output (float64, null when the case failed), then `residual` (vib_amp at the move's
    end, null when the move did not arrive by the stop time or the case failed),
    `arrived`, `status` ("ok" or "failed"), `error` (why it failed, empty when it ran) and
    `message` (the unit's warnings and errors). Units and descriptions ride along as
    field metadata (the plots label their axes with them)."""

    def meta(var, what=None):
        return {"unit": var.unit, "description": what or var.description}

    fields = [pa.field("case", pa.string()), pa.field("index", pa.int64())]
    for name in grid.names:
        var = grid.variables[name]
        fields.append(pa.field(name, _ARROW.get(var.type, pa.string()), metadata=meta(var)))
    for o in grid.outputs:
        what = o.variable.description if o.reducer is None else f"{o.reducer} of {o.variable.description}"
        fields.append(pa.field(o.column, pa.float64(), metadata=meta(o.variable, what)))
    vib = grid.variables["vib_amp"]
    fixed = {
        "residual": pa.field("residual", pa.float64(), metadata=meta(
            vib, "vib_amp at the end of the move (t = T), the move's residual vibration amplitude (eq. 15); "
            "null when the move did not end by the stop time, for a command without a designed end (T = 0) "
            "and for a failed case")),
        "arrived": pa.field("arrived", pa.bool_(), metadata={
            "unit": "", "description": "whether the move ended by the stop time (T <= stop time and the jib "
            "no longer moving there); null for a failed case"}),
        "status": pa.field("status", pa.string(), metadata={
            "unit": "", "description": "ok: the case ran to its stop time; failed: it did not (see error)"}),
        "error": pa.field("error", pa.string(), metadata={
            "unit": "", "description": "why the case failed; empty when it ran"}),
        "message": pa.field("message", pa.string(), metadata={
            "unit": "", "description": "the unit's warnings and errors for this case, and the sweep's own note "
            "when the move did not arrive"}),
    }
    fields += [fixed[c] for c in FIXED_COLUMNS if c in fixed]
    # the start value columns, for readers that must tell them from outputs (the plots)
    return pa.schema(fields, metadata={"start": ",".join(grid.names)})


class ResultStore:
    """The results directory of one sweep."""

    def __init__(self, path: str | Path, grid: Grid):
        self.out = Path(path)
        self.csv = output_kind(self.out) == ".csv"
        if self.csv:
            if self.out.exists():
                raise StoreError(
                    f"{self.out} exists: a CSV is written once, when its sweep has finished, and never "
                    "extended; remove it or give another --out (a .parquet directory can be extended)"
                )
            self.path = self.out.with_name(self.out.name + PARTS_SUFFIX)
        else:
            self.path = self.out
        self.schema = schema(grid)
        self.start_names = list(grid.names)
        # the columns are part of the settings: a directory of another layout is refused
        settings = {**grid.run_settings(), "columns": self.schema.names}
        if self.path.exists() and not self.path.is_dir():
            raise StoreError(f"{self.path} exists and is not a results directory (a Parquet dataset directory)")
        self.path.mkdir(parents=True, exist_ok=True)
        manifest = self.path / MANIFEST
        if manifest.exists():
            old = json.loads(manifest.read_text())
            if old != settings:
                diff = {k: (old.get(k), v) for k, v in settings.items() if old.get(k) != v}
                raise StoreError(
                    f"{self.path} holds results of other run settings {diff} (old, new); "
                    "give another --out, or remove it to start over"
                )
        else:
            _atomic_write(manifest, json.dumps(settings, indent=1).encode())
        # leftovers of a sweep killed while writing: never complete, never read
        for tmp in self.path.glob(".part-*"):
            tmp.unlink(missing_ok=True)

    def done_keys(self) -> set[str]:
        """The case keys already in the directory."""
        return {r["case"] for r in self.done_rows()}

    def done_rows(self) -> list[dict]:
        """The rows already in the directory without their outputs: key, index, start
        values, residual, arrived, status, error and message."""
        columns = ["case", "index", *self.start_names, *(c for c in FIXED_COLUMNS if c not in ("case", "index"))]
        rows: list[dict] = []
        for f in self.parts():
            try:
                rows += pq.read_table(f, columns=columns).to_pylist()
            except (OSError, pa.ArrowException) as e:
                broken = f.with_name(f".broken-{f.name}")
                os.replace(f, broken)
                print(f"crane-sweep: {f} is unreadable ({e}); set aside as {broken.name}, its cases run again",
                      file=sys.stderr)
        return rows

    def parts(self) -> list[Path]:
        return sorted(self.path.glob("part-*.parquet"))

    def write(self, rows: list[dict]) -> Path:
        """Writes one finished batch as its own file (atomically)."""
        table = pa.Table.from_pylist(rows, schema=self.schema)
        name = f"part-{rows[0]['index']:09d}-{uuid.uuid4().hex[:8]}.parquet"
        tmp = self.path / f".{name}"
        pq.write_table(table, tmp)
        # The rename makes the file appear complete to every reader, and a killed process
        # cannot undo it; no fsync (it costs tens of ms a batch on a busy disk): a file
        # lost to a power cut is set aside on the next start and its cases run again.
        os.replace(tmp, self.path / name)
        return self.path / name

    def finish(self) -> Path:
        """Called when every case of the grid is in: a CSV output is written (under a
        dot-name, then renamed) and its working directory removed; a Parquet directory is
        complete as it is. Returns the results' path."""
        if not self.csv:
            return self.out
        tmp = self.out.with_name(f".{self.out.name}.tmp")
        pcsv.write_csv(read_results(self.path), tmp)
        os.replace(tmp, self.out)
        shutil.rmtree(self.path)
        return self.out


def _atomic_write(path: Path, data: bytes):
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def read_results(path: str | Path) -> pa.Table:
    """All rows of a results directory (or one Parquet file), sorted by grid index."""
    p = Path(path)
    if p.suffix.lower() == ".csv":
        raise StoreError(
            f"{p}: a CSV holds no column types or units; read the Parquet results (a sweep with "
            "--out NAME.parquet), or the CSV with any CSV reader"
        )
    files = sorted(p.glob("part-*.parquet")) if p.is_dir() else [p]
    if not files:
        raise StoreError(f"{p} holds no results (no part-*.parquet files)")
    tables = [pq.read_table(f) for f in files]
    table = pa.concat_tables(tables)
    return table.sort_by("index")

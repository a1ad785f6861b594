"""The sweep's grid: start values and their ranges, outputs, stop time and step.

A grid file is TOML:

    [start]
    h = { linspace = [0.02, 0.03, 5] }      # 5 values, ends included
    command = ["msic", "zvd"]               # enumerations by item name
    n_modes = [1]                           # a list, or a single value
    a = { uniform = [0.25, 0.35], samples = 8, seed = 1 }   # random draws, reproducible
    rho = { normal = [1000, 20], samples = 4, seed = 2 }
    [run]
    stop_time = 5.0                         # or "T": the end of each case's command
    step = 1e-3                             # communication step; outputs are sampled at every step
    outputs = ["vib_amp", "psi", "max_abs(delta)", "max_abs(theta)"]

The cases are the full product of the start value lists, in the order the names
are given (the last name varies fastest). Names, types, enumeration items and
units come from the unit's modelDescription.xml, never from this file: an
enumeration item that the unit does not declare is refused with the items it does.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description

# Bound on the cases of one grid, checked before any is built: 10^7 cases is
# past any sweep this tool is for (a 10^6-case sweep is its largest use).
MAX_CASES = 10_000_000
# Bound on the communication steps of one case (a typo such as step = 1e-9).
MAX_STEPS_PER_CASE = 10_000_000

# The columns every result row has besides its start values and outputs (store.py gives
# their types): the case's key and grid index, its residual (vib_amp at the move's end),
# whether the move arrived by the stop time, whether the case ran, why not, and what the
# unit logged.
FIXED_COLUMNS = ("case", "index", "residual", "arrived", "status", "error", "message")
# The variables the sweep reads of every case: the command's duration (the move's end,
# and the stop time "T") and the residual vibration amplitude (eq. 15) at that end.
REQUIRED_VARIABLES = ("T", "vib_amp")

_OUTPUT_RE = re.compile(r"^\s*(max_abs|max|min)\s*\(\s*([^()\s]+)\s*\)\s*$")


class GridError(ValueError):
    """A grid that cannot be run; the message names the entry and what is allowed."""


@dataclass(frozen=True)
class Variable:
    """What the sweep needs of one FMU variable."""

    name: str
    vr: int
    type: str  # Real, Integer, Enumeration, Boolean, String
    causality: str
    variability: str
    unit: str
    description: str
    items: dict[str, int] = field(default_factory=dict)  # enumeration item name -> value


@dataclass(frozen=True)
class Output:
    """One output column: the variable's value at the stop time, or a reduction over
    its samples at every communication point (`max_abs`, `max`, `min`)."""

    spec: str
    variable: Variable
    reducer: str | None

    @property
    def column(self) -> str:
        return self.variable.name if self.reducer is None else f"{self.reducer}_{self.variable.name}"


@dataclass(frozen=True)
class Case:
    """One run: its position in the grid, its stable key and its start values."""

    index: int
    key: str
    values: dict


@dataclass
class Grid:
    """A parsed grid, checked against the unit's variables."""

    names: list[str]
    axes: dict[str, list]
    variables: dict[str, Variable]
    outputs: list[Output]
    stop_time: float | str  # seconds, or "T"
    step: float
    guid: str

    @property
    def n_cases(self) -> int:
        return math.prod(len(v) for v in self.axes.values())

    def cases(self):
        """The cases in grid order, each with its key (see `case_key`)."""
        for index, combo in enumerate(itertools.product(*(self.axes[n] for n in self.names))):
            values = dict(zip(self.names, combo))
            yield Case(index, case_key(values), values)

    def run_settings(self) -> dict:
        """What, besides the start values, decides a case's results (kept with them)."""
        return {
            "guid": self.guid,
            "stop_time": self.stop_time,
            "step": self.step,
            "outputs": [o.spec for o in self.outputs],
            "start": self.names,
        }


def case_key(values: dict) -> str:
    """A key that depends only on the case's start values (names and exact values,
    not their order or position in the grid): a restarted sweep finds its cases by it
    even when the grid gained or lost values."""
    canon = json.dumps({k: _canonical(v) for k, v in sorted(values.items())}, sort_keys=True)
    return hashlib.sha256(canon.encode()).hexdigest()[:24]


def _canonical(v):
    # float.hex is exact: 0.1 and 0.1000000000000001 are different cases
    if isinstance(v, float):
        return {"f": v.hex()}
    return v


def unit_variables(fmu: str | Path) -> tuple[dict[str, Variable], str]:
    """The unit's variables by name, with enumeration items, and its GUID."""
    try:
        md = read_model_description(str(fmu))
    except Exception as e:  # noqa: BLE001 -- FMPy raises several kinds for a missing or broken unit
        raise GridError(f"cannot read the unit {fmu}: {e}") from None
    out = {}
    for v in md.modelVariables:
        items = {}
        if v.type == "Enumeration" and v.declaredType is not None:
            items = {it.name: int(it.value) for it in v.declaredType.items}
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""
        out[v.name] = Variable(
            v.name, v.valueReference, v.type, v.causality, v.variability, unit, v.description or "", items
        )
    return out, md.guid


def load_grid(path: str | Path, fmu: str | Path) -> Grid:
    """Reads and checks the grid file `path` against the unit `fmu`."""
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise GridError(f"cannot read the grid file {path}: {e.strerror}") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise GridError(f"{path} is not valid TOML: {e}") from None
    return parse_grid(doc, fmu)


def parse_grid(doc: dict, fmu: str | Path) -> Grid:
    """Checks a grid given as a dict (the TOML document's tables) against the unit."""
    variables, guid = unit_variables(fmu)
    missing = [n for n in REQUIRED_VARIABLES if n not in variables]
    if missing:
        raise GridError(f"the unit {fmu} has no variable(s) {missing}: the sweep reads them from every case")
    unknown = set(doc) - {"start", "run"}
    if unknown:
        raise GridError(f"unknown table(s) {sorted(unknown)}: a grid has [start] and [run]")
    start = doc.get("start", {})
    run = doc.get("run", {})
    if not isinstance(start, dict) or not isinstance(run, dict):
        raise GridError("[start] and [run] must be tables")
    unknown = set(run) - {"stop_time", "step", "outputs"}
    if unknown:
        raise GridError(f"unknown [run] key(s) {sorted(unknown)}: allowed are stop_time, step, outputs")

    axes = {}
    for name, spec in start.items():
        var = variables.get(name)
        if var is None:
            raise GridError(f"[start] {name}: the unit has no variable {name!r}{_did_you_mean(name, variables)}")
        if var.causality not in ("parameter", "input") or var.variability == "constant":
            raise GridError(
                f"[start] {name}: it is a {var.causality} ({var.variability}); only parameters and inputs "
                "take start values"
            )
        values = [_convert(var, v) for v in _expand(name, spec)]
        if not values:
            raise GridError(f"[start] {name}: no values; give a list, a linspace or samples")
        axes[name] = values
    n_cases = math.prod(len(v) for v in axes.values())
    if n_cases > MAX_CASES:
        raise GridError(f"the grid has {n_cases} cases, more than the {MAX_CASES} one sweep may have")

    stop = run.get("stop_time")
    if stop is None:
        raise GridError('[run] stop_time is missing: give seconds > 0, or "T" (the end of the command)')
    if isinstance(stop, str):
        if stop != "T":
            raise GridError(f'[run] stop_time = {stop!r}: give seconds > 0, or "T" (the end of the command)')
    elif isinstance(stop, bool) or not isinstance(stop, int | float) or not (math.isfinite(stop) and stop > 0):
        raise GridError(f'[run] stop_time = {stop!r}: give seconds > 0, or "T" (the end of the command)')
    else:
        stop = float(stop)
    step = run.get("step", 1e-3)
    if isinstance(step, bool) or not isinstance(step, int | float) or not (math.isfinite(step) and step > 0):
        raise GridError(f"[run] step = {step!r}: the communication step must be a number of seconds > 0")
    step = float(step)
    if isinstance(stop, float) and stop / step > MAX_STEPS_PER_CASE:
        raise GridError(
            f"[run] stop_time / step = {stop / step:.3g} communication steps per case, more than "
            f"{MAX_STEPS_PER_CASE}"
        )
    specs = run.get("outputs")
    if not isinstance(specs, list) or not specs or not all(isinstance(s, str) for s in specs):
        raise GridError('[run] outputs must be a non-empty list of names, e.g. ["vib_amp", "max_abs(delta)"]')
    outputs = [_output(s, variables) for s in specs]
    columns = [o.column for o in outputs]
    clash = sorted({c for c in columns if columns.count(c) > 1 or c in axes or c in FIXED_COLUMNS})
    if clash:
        raise GridError(f"[run] outputs: column(s) {clash} appear twice or clash with a start value or a fixed column")
    return Grid(list(axes), axes, variables, outputs, stop, step, guid)


def _did_you_mean(name, variables):
    close = [n for n in variables if n.lower() == name.lower() or n.startswith(name) or name.startswith(n)]
    return f" (did you mean {', '.join(sorted(close)[:5])}?)" if close else ""


def _expand(name: str, spec) -> list:
    """The values of one [start] entry."""
    if isinstance(spec, list):
        return spec
    if not isinstance(spec, dict):
        return [spec]
    keys = set(spec)
    if keys == {"linspace"}:
        lin = spec["linspace"]
        if not (isinstance(lin, list) and len(lin) == 3 and isinstance(lin[2], int) and lin[2] >= 1):
            raise GridError(f"[start] {name}: linspace = [first, last, count] with an integer count >= 1")
        if lin[2] > MAX_CASES:
            raise GridError(f"[start] {name}: linspace count {lin[2]} is above {MAX_CASES}")
        return [float(x) for x in np.linspace(float(lin[0]), float(lin[1]), lin[2])]
    for dist in ("uniform", "normal"):
        if dist in keys:
            if keys != {dist, "samples", "seed"}:
                raise GridError(f"[start] {name}: {dist} needs exactly {dist} = [a, b], samples = N and seed = S")
            ab, n, seed = spec[dist], spec["samples"], spec["seed"]
            if not (isinstance(ab, list) and len(ab) == 2 and all(isinstance(x, int | float) for x in ab)):
                raise GridError(f"[start] {name}: {dist} = [a, b] with two numbers")
            if not (isinstance(n, int) and 1 <= n <= MAX_CASES) or not isinstance(seed, int):
                raise GridError(f"[start] {name}: samples must be an integer 1..{MAX_CASES} and seed an integer")
            # one generator per entry, so adding another random entry does not move these draws
            rng = np.random.default_rng(seed)
            draws = rng.uniform(ab[0], ab[1], n) if dist == "uniform" else rng.normal(ab[0], ab[1], n)
            return [float(x) for x in draws]
    raise GridError(
        f"[start] {name}: {spec!r} is not a value list; use [..], {{ linspace = [a, b, n] }}, "
        "{ uniform = [a, b], samples = N, seed = S } or { normal = [mean, sd], samples = N, seed = S }"
    )


def _convert(var: Variable, v):
    """A TOML value as the sweep stores it for this variable (enumerations by item name)."""
    t = var.type
    if t == "Real":
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise GridError(f"[start] {var.name} = {v!r}: a number is needed ({var.unit or 'no unit'})")
        return float(v)
    if t == "Integer":
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if isinstance(v, bool) or not isinstance(v, int):
            raise GridError(f"[start] {var.name} = {v!r}: an integer is needed")
        return v
    if t == "Enumeration":
        if isinstance(v, str) and v in var.items:
            return v
        allowed = ", ".join(f"{k} ({n})" for k, n in var.items.items())
        if isinstance(v, int) and not isinstance(v, bool):
            for k, n in var.items.items():
                if n == v:
                    return k
        raise GridError(f"[start] {var.name} = {v!r}: not one of the unit's items {allowed}")
    if t == "Boolean":
        if not isinstance(v, bool):
            raise GridError(f"[start] {var.name} = {v!r}: true or false is needed")
        return v
    if not isinstance(v, str):
        raise GridError(f"[start] {var.name} = {v!r}: a string is needed")
    return v


def _output(spec: str, variables: dict[str, Variable]) -> Output:
    m = _OUTPUT_RE.match(spec)
    reducer, name = (m.group(1), m.group(2)) if m else (None, spec.strip())
    var = variables.get(name)
    if var is None:
        raise GridError(
            f"[run] outputs: {spec!r} names no variable of the unit{_did_you_mean(name, variables)}; "
            "give a name (its value at the stop time) or max_abs(name), max(name), min(name)"
        )
    if var.type not in ("Real", "Integer"):
        raise GridError(f"[run] outputs: {name} is a {var.type}; only Real and Integer variables are kept")
    return Output(spec, var, reducer)

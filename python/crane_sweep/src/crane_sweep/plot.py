"""The classic pictures from a results directory, as PNG, SVG or PDF (by the file's extension):

- `crane-sweep plot residual RESULTS --x h --out fig.png`: a residual (default
  `vib_amp`) against one start value, a curve per command (the paper's Fig. 13);
  with TORB rows in the results it is drawn in percent of TORB's residual on the
  same plant, with the 5 % tolerance band.
- `crane-sweep plot map RESULTS --x h --y a --out map.png`: the worst residual over
  every other start value on the (x, y) grid, as a colour map.

Rows can be picked with `--where name=value` (e.g. `--where command=msic`).
Axis labels carry the units stored with the results; legends stand outside the axes, so no
curve is hidden; numbers in labels show six significant digits.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .store import StoreError, read_results  # noqa: E402

REFERENCE = "torb"
BAND_PERCENT = 5.0  # MODEL.md §6: the tolerance band


class PlotError(ValueError):
    """A plot that cannot be drawn from these results; says what is missing."""


def _label(table, column):
    f = table.schema.field(column)
    unit = (f.metadata or {}).get(b"unit", b"").decode()
    return f"{column} [{unit}]" if unit and unit != "1" else column


def _usable(table):
    """The rows a residual picture may use: the case ran and its move ended by the stop
    time (a row with arrived = false holds mid-move values)."""
    return [r for r in table.to_pylist() if not r["error"] and r.get("arrived") is not False]


def _rows(table, where):
    rows = _usable(table)
    for cond in where:
        name, _, value = cond.partition("=")
        if name not in table.column_names:
            raise PlotError(f"--where {cond}: the results have no column {name!r}")
        rows = [r for r in rows if str(r[name]) == value or _same_number(r[name], value)]
    if not rows:
        after = f" after --where {' '.join(where)}" if where else ""
        raise PlotError(f"no successful rows that arrived left to plot{after}")
    return rows


def _same_number(x, text):
    try:
        return isinstance(x, float) and math.isclose(x, float(text), rel_tol=1e-12)
    except ValueError:
        return False


def _percent_of_reference(rows, all_rows, y, plant_columns):
    """y as percent of the TORB row on the same plant (same plant_columns), when the
    results have TORB rows; None when they have none."""
    ref = {}
    for r in all_rows:
        if r.get("command") == REFERENCE and r.get(y) is not None:
            ref.setdefault(tuple(r[c] for c in plant_columns), r[y])
    if not ref:
        return None
    out = []
    for r in rows:
        k = tuple(r[c] for c in plant_columns)
        out.append(100.0 * r[y] / ref[k] if k in ref and ref[k] else float("nan"))
    return out


def _plant_columns(table, x_columns):
    # The plant is fixed by the varied start values that TORB responds to: the plotted
    # axes plus every start value besides the command's design settings.
    design = {"command", "dtau", "decel", "n_design", "h_design", "a_design", "shaper_modes", "v_tol",
              "sine_terms", "robust_h", "robust_a", "robust_samples", "robust_tol", "spill_max",
              "t_a_target", "dtau_grid", "replan"}
    return sorted(set(x_columns) | {c for c in _start_names(table) if c not in design})


def _start_names(table):
    meta = table.schema.metadata or {}
    names = meta.get(b"start")
    return names.decode().split(",") if names else []


FORMATS = (".png", ".svg", ".pdf")


def _check_format(out):
    suffix = str(out)[str(out).rfind("."):].lower() if "." in str(out) else ""
    if suffix not in FORMATS:
        raise PlotError(f"{out}: a figure is written as PNG, SVG or PDF, chosen by the file's extension "
                        f"(.png, .svg or .pdf), not {suffix or 'a name without an extension'}")


def _value(v):
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def residual_plot(table, x, y="vib_amp", where=(), out="residual.png", title=None):
    """y against x, a curve per command (and per other design setting that varies)."""
    _check_format(out)
    fig = residual_figure(table, x, y, where, title)
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)
    return out


def residual_figure(table, x, y="vib_amp", where=(), title=None):
    """The figure of `residual_plot`, its legend right of the axes in as many columns as needed."""
    for c in (x, y):
        if c not in table.column_names:
            raise PlotError(f"the results have no column {c!r}; they have {table.column_names}")
    all_rows = _usable(table)
    rows = _rows(table, where)
    plant = _plant_columns(table, [x])
    pct = _percent_of_reference(rows, all_rows, y, plant)
    starts = _start_names(table)
    # a curve per combination of the other start values that vary among the rows
    others = [c for c in starts if c != x and len({r[c] for r in rows}) > 1]
    curves = defaultdict(list)
    for i, r in enumerate(rows):
        if pct is not None and r.get("command") == REFERENCE:
            continue
        label = ", ".join(f"{c} = {_value(r[c])}" for c in others) or y
        curves[label].append((r[x], pct[i] if pct is not None else r[y]))
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    for label, pts in sorted(curves.items()):
        pts.sort()
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, label=label)
    ax.set_xlabel(_label(table, x))
    if pct is not None:
        ax.axhline(BAND_PERCENT, color="grey", ls="--", lw=1, label=f"{BAND_PERCENT:g} % band")
        ax.set_ylabel(f"{y}, % of TORB's on the same plant")
    else:
        ax.set_ylabel(_label(table, y))
    ax.set_title(title or f"{y} against {x}")
    ax.grid(alpha=0.3)
    entries = len(ax.get_legend_handles_labels()[0])
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
              ncol=max(1, math.ceil(entries / 28)))
    fig.tight_layout()
    return fig


def map_plot(table, x, y, z="vib_amp", where=(), out="map.png", title=None):
    """The worst (largest) z over all other start values on the (x, y) grid."""
    _check_format(out)
    for c in (x, y, z):
        if c not in table.column_names:
            raise PlotError(f"the results have no column {c!r}; they have {table.column_names}")
    all_rows = _usable(table)
    rows = _rows(table, where)
    plant = _plant_columns(table, [x, y])
    pct = _percent_of_reference(rows, all_rows, z, plant)
    worst = {}
    for i, r in enumerate(rows):
        if pct is not None and r.get("command") == REFERENCE:
            continue
        v = pct[i] if pct is not None else r[z]
        k = (r[x], r[y])
        if not math.isnan(v):
            worst[k] = max(worst.get(k, -math.inf), v)
    if not worst:
        raise PlotError("no values to map (only reference rows, or no TORB row on the same plants)")
    xs = sorted({k[0] for k in worst})
    ys = sorted({k[1] for k in worst})
    grid = np.full((len(ys), len(xs)), np.nan)
    for (a, b), v in worst.items():
        grid[ys.index(b), xs.index(a)] = v
    fig, ax = plt.subplots(figsize=(6.5, 5), dpi=120)
    mesh = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis")
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label(f"worst {z}, % of TORB's" if pct is not None else f"worst {_label(table, z)}")
    if pct is not None and np.nanmin(grid) < BAND_PERCENT < np.nanmax(grid) and len(xs) > 1 and len(ys) > 1:
        cs = ax.contour(xs, ys, grid, levels=[BAND_PERCENT], colors="white", linewidths=1.2)
        ax.clabel(cs, fmt=f"{BAND_PERCENT:g} %%", fontsize=8)
    ax.set_xlabel(_label(table, x))
    ax.set_ylabel(_label(table, y))
    ax.set_title(title or f"worst {z} over the other start values")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="crane-sweep plot", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="kind", required=True)
    r = sub.add_parser("residual", help="a residual against one start value, a curve per command")
    r.add_argument("results")
    r.add_argument("--x", required=True, help="the start value on the x axis, e.g. h")
    r.add_argument("--y", default="vib_amp", help="the output drawn (default vib_amp)")
    m = sub.add_parser("map", help="worst residual on a 2-D grid of two start values")
    m.add_argument("results")
    m.add_argument("--x", required=True, help="e.g. h")
    m.add_argument("--y", required=True, help="e.g. a")
    m.add_argument("--z", default="vib_amp", help="the output mapped (default vib_amp)")
    for q in (r, m):
        q.add_argument("--where", action="append", default=[], help="name=value: keep only these rows")
        q.add_argument("--title")
        q.add_argument("--out", required=True, help="the figure to write: .png, .svg or .pdf")
    a = p.parse_args(argv)
    try:
        table = read_results(a.results)
        if a.kind == "residual":
            residual_plot(table, a.x, a.y, a.where, a.out, a.title)
        else:
            map_plot(table, a.x, a.y, a.z, a.where, a.out, a.title)
    except (PlotError, StoreError, OSError) as e:
        print(f"crane-sweep plot: {e}", file=sys.stderr)
        return 2
    print(a.out)
    return 0

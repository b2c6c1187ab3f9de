"""Section 15, where each controller works: the suppression maps of
validation/control_map.py (its map.csv and spot_checks.csv), copied as measured, with the
98 % contour. The script and this section share the summary and the figure, so that
CONTROL_MAP.md and the report say the same thing.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from vivsim.post.style import figure, plt, save, styled
from vivsim.report.context import Context
from vivsim.report.prose import lead
from vivsim.report.tables import Table

CONTROLLERS = ("smc", "nn-simple", "nn-composite")
LABELS = {"smc": "SMC", "nn-simple": "simple learning", "nn-composite": "composite learning"}
#: the suppression (%) a map point must reach: the robustness benchmark's target
TARGET = 98.0
#: the maps' names and what the figure and tables call their axes (key, label)
AXES = {"disturbance": (("omega", r"disturbance $\omega$ (rad/s)"),
                        ("actuator_fraction", "actuator fraction")),
        "plant": (("ur", "$U_r$"), ("mass_ratio", "$m^*$"))}  # fmt: skip
WHAT = {"disturbance": "disturbance-and-actuator", "plant": "plant"}


def read_rows(path: Path) -> list[dict]:
    """A CSV of the script's, numbers as floats."""
    with open(path, newline="") as f:
        return [{k: _num(v) for k, v in r.items()} for r in csv.DictReader(f)]


def where(r: dict) -> str:
    """A map point in words."""
    if r["map"] == "disturbance":
        return (
            f"omega {r['omega']:.3g} rad/s = {r['omega'] / r['omega_n']:.2f} omega_n, "
            f"actuator {r['actuator_fraction']:+.1f}"
        )
    return f"m* {r['mass_ratio']:g}, Ur {r['ur']:g}"


def attach_map(rows: list[dict], spots: list[dict]) -> list[dict]:
    """The spot checks with the map's suppression at their point (`map_KIND`; None if the
    point is not on the map)."""
    at = {(r["map"], r["a"], r["b"]): r for r in rows}
    out = []
    for s in spots:
        m = at.get((s["map"], s["a"], s["b"]))
        out.append({**s, **{f"map_{k}": (m[f"{k}_suppression"] if m else None)
                            for k in CONTROLLERS}})  # fmt: skip
    return out


def summary_sentences(rows: list[dict], spots: list[dict]) -> list[str]:
    """One sentence per map, one on composite against SMC, one on the spot checks; each
    decided by the counts it cites."""
    lines = []
    for name, what in WHAT.items():
        part = [r for r in rows if r["map"] == name]
        if not part:
            continue
        counts = ", ".join(f"{LABELS[k]} on {sum(r[f'{k}_suppression'] >= TARGET for r in part)}"
                           for k in CONTROLLERS)  # fmt: skip
        worst = min(part, key=lambda r: r["nn-composite_suppression"])
        lines.append(
            f"On the {what} map's {len(part)} points, suppression reaches {TARGET:g} "
            f"% with {counts}; composite learning's worst point is "
            f"{worst['nn-composite_suppression']:.2f} % ({where(worst)})."
        )
    if rows:
        beats = sum(r["nn-composite_y_max"] < r["smc_y_max"] and r["nn-composite_rms"]
                    < r["smc_rms"] for r in rows)  # fmt: skip
        lines.append(
            f"Composite learning beats SMC in both controlled y_max and RMS on {beats} "
            f"of {len(rows)} map points."
        )
    pairs = [(s, k) for s in spots for k in CONTROLLERS if s.get(f"map_{k}") is not None]
    if pairs:
        same = sum((s[f"{k}_suppression"] >= TARGET) == (s[f"map_{k}"] >= TARGET)
                   for s, k in pairs)  # fmt: skip
        diff = max(abs(s[f"{k}_suppression"] - s[f"map_{k}"]) for s, k in pairs)
        lines.append(
            f"The {spots[0]['model']} spot checks fall on the same side of {TARGET:g} "
            f"% as the map in {same} of {len(pairs)} (point, controller) pairs; the "
            f"largest difference in suppression is {diff:.2f} points."
        )
    return lines


def _edges(values: list[float], log: bool) -> np.ndarray:
    """Cell edges around the centres `values` (midway, in log space if `log`)."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    if v.size == 1:
        edges = np.array([v[0] - 0.1, v[0] + 0.1])
    else:
        mid = (v[1:] + v[:-1]) / 2
        edges = np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])
    return np.exp(edges) if log else edges


@styled()
def map_figure(rows: list[dict], spots: list[dict], path: Path, label: str = "") -> Path:
    """Suppression over each map (columns) for each controller (rows), clipped at 80 %, the
    98 % contour in white and the spot checks as open red circles."""
    from matplotlib.colors import Normalize

    maps = [(n, [r for r in rows if r["map"] == n]) for n in AXES]
    maps = [(n, p) for n, p in maps if p]
    fig, axes = figure(5.6, len(CONTROLLERS), len(maps), squeeze=False, sharex="col",
                       sharey="col")  # fmt: skip
    norm, mesh = Normalize(80.0, 100.0), None
    for col, (name, part) in enumerate(maps):
        (kx, label_x), (ky, label_y) = AXES[name]
        xs, ys = sorted({r[kx] for r in part}), sorted({r[ky] for r in part})
        log_x, log_y = name == "disturbance", name == "plant"
        for row, kind in enumerate(CONTROLLERS):
            ax = axes[row, col]
            grid = np.full((len(ys), len(xs)), np.nan)
            for r in part:
                grid[ys.index(r[ky]), xs.index(r[kx])] = r[f"{kind}_suppression"]
            mesh = ax.pcolormesh(_edges(xs, log_x), _edges(ys, log_y), np.clip(grid, 80, 100),
                                 cmap="viridis", norm=norm, shading="flat")  # fmt: skip
            if min(len(xs), len(ys)) > 1 and np.nanmin(grid) < TARGET < np.nanmax(grid):
                ax.contour(xs, ys, grid, levels=[TARGET], colors="w", linewidths=1.2)
            for s in (s for s in spots if s["map"] == name):
                ax.plot(s[kx], s[ky], "o", mfc="none", mec="r", ms=5, mew=1.0)
            ax.set_title(LABELS[kind])
            if log_x:
                ax.set_xscale("log")
            if log_y:
                ax.set_yscale("log")
            if row == len(CONTROLLERS) - 1:
                ax.set_xlabel(label_x)
            ax.set_ylabel(label_y)
        ticks = xs[::4] if log_x else xs[::2]  # every other octave: room for each label
        axes[-1, col].set_xticks(ticks, [f"{t:g}" for t in ticks])
        axes[-1, col].xaxis.set_minor_locator(plt.NullLocator())
        if log_y:
            axes[0, col].set_yticks(ys, [f"{y:g}" for y in ys])
            axes[0, col].yaxis.set_minor_locator(plt.NullLocator())
    bar = fig.colorbar(mesh, ax=axes.ravel().tolist(), orientation="horizontal",
                       shrink=0.8, aspect=30)  # fmt: skip
    bar.set_label(f"suppression (%), clipped at 80; white: {TARGET:g} %")
    return save(fig, path, label)


METHODS = (
    "validation/control_map.py's docstring defines the maps: each point is one free run to "
    "t_on = 100 s and the three controllers (robust variant, default gains) forked from it to "
    "200 s; suppression = 100 (1 - y_max,controlled / y_max,free), y_max,controlled over "
    "[t_on + 20 s, 200 s]. Where the free amplitude is small (off lock-in) the same residual "
    "is a smaller suppression: map.csv gives the controlled y_max and RMS beside it. The wake "
    "model takes its packaged calibration where one covers the point and the generic "
    "coefficients elsewhere (map.csv's calibration column); the spot checks' free y_max "
    "against the map's shows what that does. Its CONTROL_MAP.md beside map.csv has the date, "
    "the machine, every point and the spot checks on the Navier-Stokes solver.")


def section15(ctx: Context) -> str:
    path = ctx.control_map
    if not path.is_file():
        return f"Not available: `{path}` is missing; run `make control-map`.\n"
    rows = read_rows(path)
    spots_path = path.with_name("spot_checks.csv")
    spots = attach_map(rows, read_rows(spots_path) if spots_path.is_file() else [])
    caption = (f"From `make control-map` ({path.name}, {len(rows)} points), copied here as it "
               "was measured, not rerun by `vivsim report`.")
    fig = map_figure(rows, spots, ctx.figure_path("fig15_control_map"), ctx.mode.label)
    parts = [lead(*summary_sentences(rows, spots)[:3]),
             ctx.table(_counts_table(rows), caption, METHODS),
             ctx.figure(fig, "Suppression maps of the three controllers",
                        "Left: the disturbance's angular frequency and the actuator fraction "
                        "at the paper's cylinder; right: the plant (m*, Ur) under the paper's "
                        "uncertainty. White: the 98 % contour; red circles: the spot checks.")]
    if spots:
        parts.append(ctx.table(_spots_table(spots), summary_sentences(rows, spots)[-1]))
    return "\n".join(parts)


def _counts_table(rows: list[dict]) -> Table:
    t = Table("table15_control_map", f"Map points at {TARGET:g} % suppression or more",
              {"map": "map", "points": "points", **{k: LABELS[k] for k in CONTROLLERS},
               "worst": "composite's worst point"})  # fmt: skip
    for name in AXES:
        part = [r for r in rows if r["map"] == name]
        if part:
            worst = min(part, key=lambda r: r["nn-composite_suppression"])
            t.add(map=WHAT[name], points=len(part),
                  worst=f"{worst['nn-composite_suppression']:.2f} % at {where(worst)}",
                  **{k: sum(r[f"{k}_suppression"] >= TARGET for r in part)
                     for k in CONTROLLERS})  # fmt: skip
    return t


def _spots_table(spots: list[dict]) -> Table:
    t = Table("table15_spot_checks", f"Spot checks: suppression (%) on {spots[0]['model']} "
              "(the map's value)", {"point": "point", **{k: LABELS[k] for k in CONTROLLERS}})
    for r in spots:
        t.add(point=where(r), **{k: f"{r[f'{k}_suppression']:.2f} ({_fmt(r[f'map_{k}'])})"
                                 for k in CONTROLLERS})  # fmt: skip
    return t


def _fmt(v) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.2f}"


def _num(v: str):
    try:
        return float(v)
    except ValueError:
        return v

"""Report figures of the flow (sections 1-3): convergence, amplitude response, free vibration.

Every figure follows vivsim.post.style: single-column width (3.5 in), 8 pt text, legends below
the axes, saved as a 300-dpi PNG and a vector PDF of the same name. Each puts the paper's
values and the literature's points on the same axes as vivsim's, marks the controller and
uncertainty switch-on times, and carries the quick-mode label when the report is not on
the scenarios' own settings.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vivsim.post.metrics import window
from vivsim.post.plots import draw_vorticity
from vivsim.post.style import (
    amplitude_response,
    figure,
    legend_below,
    mark_switches,
    plt,
    save,
    styled,
)

RUN_STYLE = {"fixed": ("0.4", "-"), "free": ("C0", "-"), "free-uncertain": ("C3", "-"),
             "nn-simple": ("C2", "-"), "nn-composite": ("C1", "-"), "smc": ("C4", "-")}  # fmt: skip


def fitted_curve(h: np.ndarray, f: np.ndarray, study, points: int = 50):
    """(h, f) of the fitted f_ext + C h^p through the finest point, from h = 0 to the
    coarsest h; None for a flagged study (no order is reported, so no fit is drawn)."""
    if study.flagged or not math.isfinite(study.extrapolated):
        return None
    k = int(np.argmin(h))
    hs = np.linspace(0.0, float(np.max(h)), points)
    c = (f[k] - study.extrapolated) / h[k] ** study.order
    return hs, study.extrapolated + c * hs**study.order


@styled()
def convergence(levels: list[dict], studies: dict, literature: dict, path: Path,
                label: str = "") -> Path:
    """Cd mean, Cl amplitude and St against grid spacing, with the Richardson value and the
    fitted order line where an order is reported (not for flagged studies), and the literature."""
    quantities = (("cd_mean", "mean $C_D$"), ("cl_amplitude", "$C_L$ amplitude"),
                  ("strouhal", "St"))  # fmt: skip
    fig, axes = figure(5.2, 3, 1, sharex=True)
    h0 = next(lv["h"] for lv in levels if lv["level"] == "default")
    for ax, (key, name) in zip(axes, quantities):
        h = np.array([lv["h"] / h0 for lv in levels])
        f = np.array([lv[key] for lv in levels])
        ax.plot(h, f, "ko-", ms=3, label="vivsim")
        for x, lv in zip(h, levels):
            ax.annotate(lv["level"], (x, lv[key]), xytext=(3, 3), textcoords="offset points")
        c = studies[key]
        curve = fitted_curve(h, f, c)
        if curve is not None:
            ax.plot(*curve, "k--", lw=0.6, label="fit f + C h^p")
            ax.plot([0], [c.extrapolated], "k*", ms=7, label="Richardson extrapolation")
            ax.annotate(f"p = {c.order:.2f}", (0, c.extrapolated), xytext=(5, -9),
                        textcoords="offset points")  # fmt: skip
        else:  # flagged (vivsim.report.metrics.observed_order): no order, no fit
            ax.annotate(f"no order: {c.kind}", (0.02, 0.06), xycoords="axes fraction")
        if key in literature:
            lo, hi = literature[key]
            ax.axhspan(lo, hi, color="C2", alpha=0.3, label="Qu et al. (2013)")
        ax.set(ylabel=name, xlim=(-0.08, None))
        ax.grid(True)
    axes[-1].set(xlabel="grid spacing h / h_default")
    fig.suptitle("Fixed cylinder, Re = 150: grid convergence")
    legend_below(fig, axes, ncols=2)
    return save(fig, path, label)


@styled()
def sweep(rows: dict[str, list[dict]], ref: dict, path: Path, label: str = "") -> Path:
    """y_max/D against Ur (2-DOF and 1-DOF) with the literature's points and the paper's."""
    fig, ax = figure(3.6)
    styles = {"2dof": ("ko-", "vivsim, 2-DOF [x, y]"), "1dof": ("bs--", "vivsim, 1-DOF [y]")}
    series = {styles[k][1]: ([p["ur"] for p in pts], [p["y_max_over_D"] for p in pts],
                             styles[k][0]) for k, pts in rows.items()}  # fmt: skip
    amplitude_response(ax, series, ref, 2.56)
    ax.set_title("Amplitude response, Re 150, m* = 2.56, no damping")
    legend_below(fig, ncols=1)
    return save(fig, path, label)


def _time_panels(runs: dict, keys: tuple, ylabels: tuple, title: str, height: float = 3.6):
    """Two stacked time-series panels of several runs, switch-ons marked; (fig, axes)."""
    fig, axes = figure(height, 2, 1, sharex=True)
    marks = {}
    for role, run in runs.items():
        ts = run.result.timeseries
        for ax, key in zip(axes, keys):
            ax.plot(ts["t"], ts[key], lw=0.6, color=RUN_STYLE[role][0], label=role)
        marks.update(run.switches)
    for ax, ylabel in zip(axes, ylabels):
        mark_switches(ax, marks)
        ax.set(ylabel=ylabel)
        ax.grid(True)
    axes[1].set(xlabel="t (s)")
    axes[0].set_title(title)
    return fig, axes


@styled()
def free_response(runs: dict, paper: dict[str, float], path: Path, label: str = "") -> Path:
    """y(t) and x(t) of the free-vibration runs, the paper's +-y_max, the switch-on marked."""
    fig, axes = _time_panels(runs, ("y", "x"), ("y / D", "x / D"),
                             "Free vibration, Ur = 5, m* = 2.0 (paper cylinder)")  # fmt: skip
    for role in runs:
        if role in paper:
            for sign in (1, -1):
                axes[0].axhline(sign * paper[role], color=RUN_STYLE[role][0], lw=0.6, ls="-.",
                                label=f"paper y_max, {role}" if sign > 0 else None)  # fmt: skip
    legend_below(fig, axes, ncols=2)
    return save(fig, path, label)


@styled()
def orbit(runs: dict, windows: dict[str, tuple[float, float]], path: Path,
          label: str = "") -> Path:
    """The x-y trajectory over each run's saturated window (figure-eight of 2-DOF VIV)."""
    fig, ax = figure(3.6)
    for role, run in runs.items():
        ts = run.result.timeseries
        w = window(ts["t"], *windows[role])
        ax.plot(ts["x"][w] - ts["x"][w].mean(), ts["y"][w], lw=0.6, color=RUN_STYLE[role][0],
                label=f"{role}, t = {windows[role][0]:.0f}-{windows[role][1]:.0f} s")  # fmt: skip
    ax.set(xlabel="x - mean(x) (D)", ylabel="y (D)", title="x-y orbit, saturated free vibration")
    ax.xaxis.set_major_locator(plt.MaxNLocator(4))
    ax.grid(True)
    legend_below(fig, ncols=1)
    return save(fig, path, label)


@styled()
def forces(runs: dict, path: Path, label: str = "") -> Path:
    """Cl(t) and Cd(t), fixed against free cylinder."""
    fig, axes = _time_panels(runs, ("cl", "cd"), ("$C_L$", "$C_D$"),
                             "Force coefficients, fixed and free, Re = 150")  # fmt: skip
    legend_below(fig, axes, ncols=3)
    return save(fig, path, label)


@styled()
def vorticity(panels: list[tuple[str, object, int]], path: Path, label: str = "") -> Path:
    """Vorticity snapshots (title, Result, snapshot index) in the body-fixed frame: the
    cylinder is drawn at the origin wherever it is; the title says where it is."""
    fig, axes = figure(1.9 * len(panels) + 0.6, len(panels), 1, sharex=True)
    axes = np.atleast_1d(axes)
    cs = None
    for ax, (title, res, k) in zip(axes, panels):
        omega = res.field("vorticity", k)
        cs = draw_vorticity(ax, res.grid["r"], res.grid["theta"], omega)
        ax.set_title(f"{title}, t = {res.field_times[k]:.1f} s")
        ax.label_outer()
    fig.colorbar(cs, ax=list(axes), label="$\\omega_z$ D / U", shrink=0.8, ticks=[-3, 0, 3])
    fig.suptitle("Vorticity, body-fixed frame (cylinder centre at the origin)")
    return save(fig, path, label)


@styled()
def study(levels: dict[str, dict], path: Path, label: str = "") -> Path:
    """y_max/D against h, dt and r_outer (relative to the default run's), per dof."""
    fig, axes = figure(5.2, 3, 1)
    # the 1-DOF squares open and larger: where the two coincide (a model without a grid)
    # both still show
    styles = {"2dof": ("ko-", "2-DOF [x, y]", {"ms": 3}),
              "1dof": ("bs--", "1-DOF [y]", {"ms": 5, "mfc": "none"})}  # fmt: skip
    for dof, lv in levels.items():
        d = lv["default"]
        for ax, spacing, keys in (
            (axes[0], "h", ("coarse", "default", "fine")),
            (axes[1], "dt", tuple(k for k in lv if k.startswith("cfl")) + ("default",)),
            (axes[2], "r_outer", ("default",) + tuple(k for k in lv if k.startswith("r"))),
        ):
            x = [lv[k][spacing] / d[spacing] for k in keys]
            y = [lv[k]["values"]["y_max"] for k in keys]
            order = np.argsort(x)
            ax.plot(np.array(x)[order], np.array(y)[order], styles[dof][0], **styles[dof][2],
                    label=styles[dof][1] if spacing == "h" else None)  # fmt: skip
    for ax, xlabel in zip(axes, ("grid spacing h / h_default", "dt / dt_default",
                                 "r_outer / r_outer,default")):  # fmt: skip
        ax.set(xlabel=xlabel, ylabel="y_max / D")
        ax.grid(True)
    fig.suptitle("Moving body, Re 150, Ur = 5: convergence")
    legend_below(fig, axes, ncols=2)
    return save(fig, path, label)


def calibration(doc: dict, path: Path, label: str = "") -> Path:
    """The calibration's figure, as `vivsim calibrate` draws it."""
    from vivsim.calibration.runs import plot_calibration

    return plot_calibration(doc, path, label)

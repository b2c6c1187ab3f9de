"""Report figures of the flow (sections 1-3): convergence, amplitude response, free vibration.

PNG at 150 dpi; each figure puts the paper's values and the literature's points on the same
axes as vivsim's, marks the controller and uncertainty switch-on times, and carries the
quick-mode label in its corner when the report is not on the scenarios' own settings.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis import window  # noqa: E402
from ..plotting import draw_vorticity  # noqa: E402

DPI = 150
RUN_STYLE = {"fixed": ("0.4", "-"), "free": ("C0", "-"), "free-uncertain": ("C3", "-"),
             "nn-simple": ("C2", "-"), "nn-composite": ("C1", "-"), "smc": ("C4", "-")}  # fmt: skip


SWITCH_STYLE = {"controller on": "--", "uncertainty on": ":"}


def mark_switches(ax, marks: dict[str, float]) -> None:
    """Controller (dashed) and uncertainty (dotted) switch-on times, the same style everywhere."""
    for name, style in SWITCH_STYLE.items():
        if name in marks:
            ax.axvline(marks[name], color="k", lw=0.8, ls=style, label=name)


def save(fig, path: Path, label: str = "") -> Path:
    if label:  # quick/swapped mode: say so on the figure itself
        fig.text(0.995, 0.004, label, ha="right", va="bottom", fontsize=5.5, color="C3")
        fig.tight_layout(rect=(0, 0.03, 1, 1))
    else:
        fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def convergence(levels: list[dict], studies: dict, literature: dict, path: Path,
                label: str = "") -> Path:
    """Cd mean, Cl amplitude and St against grid spacing, Richardson value and literature."""
    quantities = (("cd_mean", "mean $C_D$"), ("cl_amplitude", "$C_L$ amplitude"),
                  ("strouhal", "St = f D / U"))  # fmt: skip
    fig, axes = plt.subplots(1, 3, figsize=(9, 3))
    h0 = next(lv["h"] for lv in levels if lv["level"] == "default")
    for ax, (key, name) in zip(axes, quantities):
        h = np.array([lv["h"] / h0 for lv in levels])
        f = np.array([lv[key] for lv in levels])
        ax.plot(h, f, "ko-", label="vivsim")
        for x, lv in zip(h, levels):
            ax.annotate(lv["level"], (x, lv[key]), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")  # fmt: skip
        ext = studies[key].extrapolated
        if math.isfinite(ext):
            ax.plot([0], [ext], "k*", ms=9, label=f"Richardson (p = {studies[key].order:.2f})")
        if key in literature:
            lo, hi = literature[key]
            ax.axhspan(lo, hi, color="C2", alpha=0.3, label="Qu et al. (2013)")
        ax.set(xlabel="grid spacing h / h_default (-)", ylabel=name, xlim=(-0.05, None))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    fig.suptitle("Fixed cylinder, Re = 150: grid convergence", fontsize=9)
    return save(fig, path, label)


def sweep(rows: dict[str, list[dict]], ref: dict, path: Path, label: str = "") -> Path:
    """y_max/D against Ur (2-DOF and 1-DOF) with the literature's points and the paper's."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    styles = {"2dof": ("ko-", "vivsim, 2-DOF [x, y]"), "1dof": ("bs--", "vivsim, 1-DOF [y]")}
    for key, points in rows.items():
        ur = [p["ur"] for p in points]
        ax.plot(ur, [p["y_max_over_D"] for p in points], styles[key][0], mfc="none",
                label=styles[key][1])  # fmt: skip
    lit = ref["sweep"]["one_dof_m2"]
    lo, hi = np.array(lit["y_max_low"]), np.array(lit["y_max_high"])
    ax.errorbar(lit["ur"], (lo + hi) / 2, yerr=(hi - lo) / 2, fmt="D", color="C2", capsize=3,
                ms=4, label="1-DOF literature: Ahn & Kallinderis (2006), Borazjani et al. (2008)")
    ax.plot([5.0], [ref["paper"]["ur5"]["y_max"]], "r*", ms=11, label="Ilbeigi et al. (2025), Ur 5")
    ax.plot([5.0], [ref["verma2022"]["ur5"]["y_max"]], "v", color="C1", ms=8,
            label="Verma et al. (2022), Ur 5")  # fmt: skip
    ax.set(xlabel="reduced velocity Ur = U / (f_n D) (-)", ylabel="y_max / D (-)",
           title="Amplitude response, Re = 150, m* = 2.56, no damping")  # fmt: skip
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return save(fig, path, label)


def free_response(runs: dict, paper: dict[str, float], path: Path, label: str = "") -> Path:
    """y(t) and x(t) of the free-vibration runs, the paper's +-y_max, the switch-on marked."""
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 4.8), sharex=True)
    marks = {}
    for role, run in runs.items():
        ts = run.result.timeseries
        color = RUN_STYLE[role][0]
        if role in paper:
            for sign in (1, -1):
                axes[0].axhline(sign * paper[role], color=color, lw=0.6, ls="-.", alpha=0.7,
                                label=f"paper y_max, {role}" if sign > 0 else None)
        axes[0].plot(ts["t"], ts["y"], lw=0.7, color=color, label=role)
        axes[1].plot(ts["t"], ts["x"], lw=0.7, color=color, label=role)
        marks.update(run.switches)
    for ax, ylabel in zip(axes, ("cross-flow y / D (-)", "in-line x / D (-)")):
        mark_switches(ax, marks)
        ax.set(ylabel=ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower right", ncol=3)
    axes[1].set(xlabel="t (s)")
    axes[0].set_title("Free vibration, Ur = 5, m* = 2.0 (paper cylinder)", fontsize=9)
    return save(fig, path, label)


def orbit(runs: dict, windows: dict[str, tuple[float, float]], path: Path,
          label: str = "") -> Path:
    """The x-y trajectory over each run's saturated window (figure-eight of 2-DOF VIV)."""
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    for role, run in runs.items():
        ts = run.result.timeseries
        w = window(ts["t"], *windows[role])
        ax.plot(ts["x"][w] - ts["x"][w].mean(), ts["y"][w], lw=0.6, color=RUN_STYLE[role][0],
                label=f"{role}, t = {windows[role][0]:.0f}-{windows[role][1]:.0f} s")  # fmt: skip
    ax.set(xlabel="x - mean(x) (D)", ylabel="y (D)", title="x-y orbit, saturated free vibration")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return save(fig, path, label)


def forces(runs: dict, path: Path, label: str = "") -> Path:
    """Cl(t) and Cd(t), fixed against free cylinder."""
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 4.8), sharex=True)
    marks = {}
    for role, run in runs.items():
        ts = run.result.timeseries
        color = RUN_STYLE[role][0]
        axes[0].plot(ts["t"], ts["cl"], lw=0.6, color=color, label=role)
        axes[1].plot(ts["t"], ts["cd"], lw=0.6, color=color, label=role)
        marks.update(run.switches)
    for ax, ylabel in zip(axes, ("lift coefficient $C_L$ (-)", "drag coefficient $C_D$ (-)")):
        mark_switches(ax, marks)
        ax.set(ylabel=ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower right", ncol=4)
    axes[1].set(xlabel="t (s)")
    axes[0].set_title("Force coefficients, fixed and free cylinder, Re = 150", fontsize=9)
    return save(fig, path, label)


def vorticity(panels: list[tuple[str, object, int]], path: Path, label: str = "") -> Path:
    """Vorticity snapshots (title, Result, snapshot index), diverging colormap, cylinder drawn."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(6, 2.5 * len(panels)), sharex=True,
                             layout="constrained")  # fmt: skip
    axes = np.atleast_1d(axes)
    cs = None
    for ax, (title, res, k) in zip(axes, panels):
        omega = res.field("vorticity", k)
        cs = draw_vorticity(ax, res.grid["r"], res.grid["theta"], omega)
        ax.set_title(f"{title}, t = {res.field_times[k]:.1f} s", fontsize=8)
        ax.label_outer()
    fig.colorbar(cs, ax=list(axes), label="vorticity $\\omega_z$ D / U (-)", shrink=0.8)
    if label:  # as a suptitle, so that the constrained layout keeps it clear of the axes
        fig.suptitle(label, fontsize=5.5, color="C3")
    fig.savefig(path, dpi=DPI)  # no tight_layout: the shared colorbar axis
    plt.close(fig)
    return path

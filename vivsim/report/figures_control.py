"""Report figures of the control (sections 4-7): estimation, suppression, SMC, controllability."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import RUN_STYLE, mark_switches, plt, save

TITLES = {"nn-simple": "simple learning", "nn-composite": "composite learning",
          "smc": "sliding-mode control", "free": "free vibration"}  # fmt: skip


def _from(run, before: float = 10.0):
    """Samples from `before` s ahead of the controller start: the controlled part of a run."""
    ts = run.result.timeseries
    keep = ts["t"] >= (run.controller_start or 0.0) - before
    return {k: v[keep] for k, v in ts.items()}, keep


def delta(runs: dict, path: Path, label: str = "") -> Path:
    """Delta (the plant's uncertainty) and the network's estimate Delta_hat."""
    fig, axes = plt.subplots(len(runs), 1, figsize=(7.5, 2.4 * len(runs)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (kind, run) in zip(axes, runs.items()):
        ts, _ = _from(run)
        ax.plot(ts["t"], ts["delta"], color="k", lw=1.0, label="$\\Delta$ (applied)")
        ax.plot(ts["t"], ts["delta_hat"], color=RUN_STYLE[kind][0], lw=0.8, ls="--",
                label="$\\hat\\Delta$ (RBF network)")  # fmt: skip
        mark_switches(ax, run.switches)
        ax.set(ylabel="$\\Delta$ (m/s$^2$)", title=f"{TITLES[kind]}, with uncertainty")
        ax.title.set_fontsize(8)
        ax.legend(fontsize=7, loc="upper right", ncol=2)
        ax.grid(alpha=0.3)
    axes[-1].set(xlabel="t (s)")
    return save(fig, path, label)


def weights(runs: dict, path: Path, label: str = "") -> Path:
    """The 15 output weights W_hat of the RBF network against time."""
    fig, axes = plt.subplots(len(runs), 1, figsize=(7.5, 2.4 * len(runs)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (kind, run) in zip(axes, runs.items()):
        _, keep = _from(run, before=2.0)
        t = run.result.timeseries["t"][keep]
        w = run.result.w_hat[keep]
        ax.plot(t, w, lw=0.6)
        mark_switches(ax, run.switches)
        ax.set(ylabel="$\\hat W_i$ (N/m)", title=f"{TITLES[kind]}: {w.shape[1]} weights")
        ax.title.set_fontsize(8)
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1].set(xlabel="t (s)")
    return save(fig, path, label)


def controlled(panels: dict[str, dict], paper: dict[str, dict], path: Path,
               label: str = "") -> Path:
    """y(t) (left) and |y| on a log scale (right), with the paper's controlled y_max levels."""
    fig, axes = plt.subplots(len(panels), 2, figsize=(9, 2.6 * len(panels)), squeeze=False)
    for row, (title, runs) in zip(axes, panels.items()):
        marks = {}
        for kind, run in runs.items():
            ts = run.result.timeseries
            color = RUN_STYLE[kind][0]
            row[0].plot(ts["t"], ts["y"], lw=0.6, color=color, label=TITLES[kind])
            w = ts["t"] >= (run.controller_start or ts["t"][0])
            row[1].semilogy(ts["t"][w], np.abs(ts["y"][w]) + 1e-12, lw=0.6, color=color)
            if kind in paper.get(title, {}):
                row[1].axhline(paper[title][kind], color=color, lw=0.9, ls="-.",
                               label=f"paper y_max, {TITLES[kind]}")  # fmt: skip
            marks.update(run.switches)
        for ax in row:
            mark_switches(ax, marks)
            ax.grid(alpha=0.3)
            ax.set(xlabel="t (s)")
        row[0].set(ylabel="y / D (-)", title=title)
        row[1].set(ylabel="|y| / D (-)", title=f"{title}: controlled part, log scale")
        row[1].set_ylim(bottom=1e-6)
        for ax in row:
            ax.title.set_fontsize(8)
        row[0].legend(fontsize=6, loc="lower left", ncol=2)
        row[1].legend(fontsize=6, loc="lower left")
    return save(fig, path, label)


def nn_vs_smc(panels: dict[str, dict], path: Path, label: str = "") -> Path:
    """y(t) under composite-learning NN control and under SMC (the paper's figure 'SMC compare')."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(7.5, 2.6 * len(panels)), squeeze=False)
    for ax, (title, runs) in zip(axes[:, 0], panels.items()):
        marks = {}
        for kind, run in runs.items():
            ts, _ = _from(run)
            ax.plot(ts["t"], ts["y"], lw=0.8, color=RUN_STYLE[kind][0], label=TITLES[kind])
            marks.update(run.switches)
        mark_switches(ax, marks)
        ax.set(xlabel="t (s)", ylabel="y / D (-)", title=title)
        ax.title.set_fontsize(8)
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    return save(fig, path, label)


def controllability(runs: dict[str, object], theory: dict[str, float], path: Path,
                    label: str = "") -> Path:
    """det M along each controlled run with the analytic -(b + Delta2)^2 levels."""
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    marks = {}
    for k, (name, run) in enumerate(runs.items()):
        ts = run.result.timeseries
        ls = "--" if run.uncertainty_start is not None else "-"
        # widths shrink run by run so that coinciding curves all stay visible
        ax.plot(ts["t"], ts["controllability_det"], lw=3.0 - 0.4 * k, ls=ls, color=f"C{k}",
                label=name)  # fmt: skip
        marks.update(run.switches)
    for text, level in theory.items():
        ax.axhline(level, color="0.5", lw=0.6, ls=":")
        ax.annotate(text, (0.01, level), xycoords=("axes fraction", "data"), fontsize=6,
                    xytext=(0, 3), textcoords="offset points")  # fmt: skip
    mark_switches(ax, marks)
    ax.set(xlabel="t (s)", ylabel="det M (1/kg$^2$)",
           title="Controllability along the controlled runs: det M = -(b + $\\Delta_2$)$^2$")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=6, ncol=2, loc="center right")
    ax.grid(alpha=0.3)
    return save(fig, path, label)

"""Report figures of the control (sections 4-7): estimation, suppression, SMC, controllability.

vivsim.post.style throughout (single column, 8 pt, legends below the axes, PNG + PDF). Controlled
amplitudes span five decades, so the comparisons of controllers plot |y| on a log scale:
on a linear scale every suppressed run is the same flat line at zero.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vivsim.report.figures import RUN_STYLE, figure, legend_below, mark_switches, save, styled

TITLES = {"nn-simple": "simple learning", "nn-composite": "composite learning",
          "smc": "sliding-mode control", "free": "free vibration"}  # fmt: skip


def _from(run, before: float = 10.0):
    """Samples from `before` s ahead of the controller start: the controlled part of a run."""
    ts = run.result.timeseries
    keep = ts["t"] >= (run.controller_start or 0.0) - before
    return {k: v[keep] for k, v in ts.items()}, keep


@styled()
def delta(runs: dict, path: Path, label: str = "") -> Path:
    """Delta (the plant's uncertainty) and the network's estimate Delta_hat."""
    fig, axes = figure(1.7 * len(runs) + 0.7, len(runs), 1, sharex=True, squeeze=False)
    axes = axes[:, 0]
    for ax, (kind, run) in zip(axes, runs.items()):
        ts, _ = _from(run)
        ax.plot(ts["t"], ts["delta"], color="k", lw=1.0, label="$\\Delta$ (applied)")
        ax.plot(ts["t"], ts["delta_hat"], color="C1", lw=0.8, ls="--",
                label="$\\hat\\Delta$ (RBF network)")  # fmt: skip
        mark_switches(ax, run.switches)
        ax.set(ylabel="$\\Delta$ (m/s$^2$)", title=f"{TITLES[kind]}, with uncertainty")
        ax.grid(True)
    axes[-1].set(xlabel="t (s)")
    legend_below(fig, axes, ncols=2)
    return save(fig, path, label)


@styled()
def weights(runs: dict, path: Path, label: str = "") -> Path:
    """The output weights W_hat of the RBF network against time."""
    fig, axes = figure(1.7 * len(runs) + 0.6, len(runs), 1, sharex=True, squeeze=False)
    axes = axes[:, 0]
    for ax, (kind, run) in zip(axes, runs.items()):
        _, keep = _from(run, before=2.0)
        t = run.result.timeseries["t"][keep]
        w = run.result.w_hat[keep]
        ax.plot(t, w, lw=0.5)
        mark_switches(ax, run.switches)
        ax.set(ylabel="$\\hat W_i$ (m/s$^2$)", title=f"{TITLES[kind]}: {w.shape[1]} weights")
        ax.grid(True)
    axes[-1].set(xlabel="t (s)")
    legend_below(fig, axes, ncols=2)
    return save(fig, path, label)


@styled()
def controlled(panels: dict[str, dict], paper: dict[str, dict], path: Path,
               label: str = "") -> Path:
    """Per panel: y(t), then |y| from the controller start on a log scale with the paper's
    controlled y_max levels."""
    fig, axes = figure(2.9 * len(panels) + 0.8, 2 * len(panels), 1, squeeze=False)
    for k, (title, runs) in enumerate(panels.items()):
        lin, log = axes[2 * k, 0], axes[2 * k + 1, 0]
        marks = {}
        for kind, run in runs.items():
            ts = run.result.timeseries
            color = RUN_STYLE[kind][0]
            lin.plot(ts["t"], ts["y"], lw=0.6, color=color, label=TITLES[kind])
            w = ts["t"] >= (run.controller_start or ts["t"][0])
            log.semilogy(ts["t"][w], np.abs(ts["y"][w]) + 1e-12, lw=0.6, color=color)
            if kind in paper.get(title, {}):
                log.axhline(paper[title][kind], color=color, lw=0.9, ls="-.",
                            label=f"paper y_max, {TITLES[kind]}")  # fmt: skip
            marks.update(run.switches)
        for ax in (lin, log):
            mark_switches(ax, marks)
            ax.grid(True)
        lin.set(ylabel="y / D", title=title)
        log.set(xlabel="t (s)", ylabel="|y| / D", title=f"{title}: controlled part")
        log.set_ylim(bottom=1e-6)
    legend_below(fig, axes, ncols=2)
    return save(fig, path, label)


@styled()
def nn_vs_smc(panels: dict[str, dict], path: Path, label: str = "") -> Path:
    """|y|(t) under composite-learning NN control and under SMC, log scale (the paper's
    figure 'SMC compare'): the two residual amplitudes differ by decades."""
    fig, axes = figure(2.0 * len(panels) + 0.7, len(panels), 1, sharex=True, squeeze=False)
    axes = axes[:, 0]
    for ax, (title, runs) in zip(axes, panels.items()):
        marks = {}
        for kind, run in runs.items():
            ts, _ = _from(run)
            ax.semilogy(ts["t"], np.abs(ts["y"]) + 1e-12, lw=0.7, color=RUN_STYLE[kind][0],
                        label=TITLES[kind])  # fmt: skip
            marks.update(run.switches)
        mark_switches(ax, marks)
        ax.set(ylabel="|y| / D", title=title)
        ax.set_ylim(bottom=1e-6)
        ax.grid(True)
    axes[-1].set(xlabel="t (s)")
    legend_below(fig, axes, ncols=2)
    return save(fig, path, label)

"""One figure style for `vivsim plot`, `vivsim sweep` and `vivsim report`.

Journal-ready: figures are drawn at a single column's width (3.5 in) with every text at
8 pt or more, legends outside the axes (below them, so they never cover the data), and
are saved as a vector PDF beside a 300-dpi PNG of the same name. The controller and
uncertainty switch-on marks and the amplitude-response plot live here, once.
"""

from __future__ import annotations

import textwrap
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vivsim.common.errors import OutputError  # noqa: E402

#: single-column width (in), the smallest font (pt), the PNG resolution (dpi)
WIDTH = 3.5
FONT = 8
DPI = 300
RC = {
    "font.size": FONT, "axes.titlesize": FONT, "axes.labelsize": FONT,
    "xtick.labelsize": FONT, "ytick.labelsize": FONT, "legend.fontsize": FONT,
    "figure.titlesize": FONT, "legend.frameon": False, "lines.linewidth": 0.8,
    "axes.linewidth": 0.6, "grid.linewidth": 0.4, "grid.alpha": 0.3,
    "xtick.major.width": 0.6, "ytick.major.width": 0.6, "savefig.dpi": DPI,
    "pdf.fonttype": 42, "ps.fonttype": 42, "axes.formatter.limits": (-3, 4),
}  # fmt: skip
SWITCH_STYLE = {"controller on": "--", "uncertainty on": ":"}


@contextmanager
def styled():
    """Matplotlib settings of every vivsim figure (only inside the block)."""
    with matplotlib.rc_context(RC):
        yield


def figure(height: float, nrows: int = 1, ncols: int = 1, **kw):
    """A single-column figure (WIDTH x height in) with a constrained layout."""
    kw.setdefault("layout", "constrained")
    return plt.subplots(nrows, ncols, figsize=(WIDTH, height), **kw)


def mark_switches(ax, marks: dict[str, float]) -> None:
    """Controller (dashed) and uncertainty (dotted) switch-on times, the same everywhere."""
    for name, style in SWITCH_STYLE.items():
        if name in marks:
            ax.axvline(marks[name], color="k", lw=0.7, ls=style, label=name)


def legend_below(fig, axes=None, ncols: int = 2) -> None:
    """One legend for the figure, below the axes (outside the data), duplicates merged."""
    seen: dict[str, object] = {}
    for ax in np.atleast_1d(axes if axes is not None else fig.axes).ravel():
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if not lab.startswith("_"):
                seen.setdefault(lab, h)
    if seen:
        fig.legend(list(seen.values()), list(seen.keys()), loc="outside lower center",
                   ncols=ncols, handlelength=1.8, columnspacing=1.0)  # fmt: skip


def label_figure(fig, label: str) -> None:
    """The quick-mode warning on the figure itself, wrapped to the figure's width."""
    if not label:
        return
    old = fig.get_suptitle()
    text = textwrap.fill(label, 62)
    fig.suptitle(f"{old}\n{text}" if old else text, color="C3")


def save(fig, path: Path, label: str = "", pdf: bool = True) -> Path:
    """`path` (PNG, 300 dpi) and, if `pdf`, the same name with .pdf (vector); closes the
    figure."""
    path = Path(path)
    label_figure(fig, label)
    try:
        fig.savefig(path.with_suffix(".png"), dpi=DPI)
        if pdf:
            fig.savefig(path.with_suffix(".pdf"))
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return path


#: m* = m / (rho pi D^2 / 4) of the 1-DOF literature's m / (rho D^2) = 2
LITERATURE_MASS_RATIO = 8.0 / np.pi


def amplitude_response(ax, series: dict[str, tuple], ref: dict, mass_ratio: float,
                       paper_points: bool = True) -> None:
    """y_max/D against Ur: `series` {label: (ur, y_max/D, matplotlib format)}; the 1-DOF
    literature only when the mass ratio is theirs (m* = 2.55 within 0.1), the paper's and
    Verma et al.'s Ur = 5 points only at the paper's m* (2.0 or 2.56 within 0.1)."""
    for label, (ur, amp, fmt) in series.items():
        ax.plot(ur, amp, fmt, mfc="none", ms=4, label=label)
    if abs(mass_ratio - LITERATURE_MASS_RATIO) < 0.1:
        lit = ref["sweep"]["one_dof_m2"]
        lo, hi = np.array(lit["y_max_low"]), np.array(lit["y_max_high"])
        ax.errorbar(lit["ur"], (lo + hi) / 2, yerr=(hi - lo) / 2, fmt="D", color="C2",
                    capsize=2, ms=3, label="1-DOF literature (Ahn & Kallinderis 2006; "
                    "Borazjani et al. 2008)")  # fmt: skip
    if paper_points and min(abs(mass_ratio - 2.0), abs(mass_ratio - 2.56)) < 0.1:
        ax.plot([5.0], [ref["paper"]["ur5"]["y_max"]], "r*", ms=8,
                label="Ilbeigi et al. (2025), Ur 5")  # fmt: skip
        ax.plot([5.0], [ref["verma2022"]["ur5"]["y_max"]], "v", color="C1", ms=5,
                label="Verma et al. (2022), Ur 5")  # fmt: skip
    ax.set(xlabel="reduced velocity Ur = U / (f_n D)", ylabel="y_max / D")
    ax.set_ylim(bottom=0)
    ax.grid(True)

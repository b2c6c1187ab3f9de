"""One figure style for `vivsim plot`, `vivsim sweep` and `vivsim report`.

Journal-ready: figures are drawn at a single column's width (3.5 in) with every text at
8 pt or more, legends outside the axes (below them, so they never cover the data, and
never wider than the figure), and are saved as a vector PDF beside a 300-dpi PNG of the
same name, both of the figure's own size (a constrained layout keeps every artist inside
it; nothing is cropped at saving). The controller and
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
from matplotlib.transforms import offset_copy  # noqa: E402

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


#: a legend keeps this far (px at the figure's dpi) from the figure's left and right edges
LEGEND_MARGIN = 2.0
#: a legend label is never wrapped narrower than this (characters)
MIN_WRAP = 16


def legend_below(fig, axes=None, ncols: int = 2):
    """One legend for the figure, below the axes (outside the data), duplicates merged.

    It always fits the figure's width: with fewer columns, and then with its labels
    wrapped onto several lines, until it does (the constrained layout makes room below)."""
    seen: dict[str, object] = {}
    for ax in np.atleast_1d(axes if axes is not None else fig.axes).ravel():
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if not lab.startswith("_"):
                seen.setdefault(lab, h)
    if not seen:
        return None
    handles, labels = list(seen.values()), list(seen.keys())
    renderer = fig.canvas.get_renderer()
    room = fig.bbox.width - 2 * LEGEND_MARGIN
    ncols, wrap = max(1, min(ncols, len(labels))), max(len(lab) for lab in labels)
    while True:
        legend = fig.legend(handles, [textwrap.fill(lab, wrap) for lab in labels],
                            loc="outside lower center", ncols=ncols, handlelength=1.8,
                            columnspacing=1.0)  # fmt: skip
        if legend.get_window_extent(renderer).width <= room or wrap <= MIN_WRAP:
            return legend
        legend.remove()
        if ncols > 1:
            ncols -= 1
        else:
            wrap = max(MIN_WRAP, int(wrap * 0.8))


def label_figure(fig, label: str) -> None:
    """The quick-mode warning on the figure itself, wrapped to the figure's width."""
    if not label:
        return
    old = fig.get_suptitle()
    renderer = fig.canvas.get_renderer()
    room = fig.bbox.width - 2 * LEGEND_MARGIN
    for wrap in range(62, MIN_WRAP - 1, -4):  # the widest lines that fit
        text = textwrap.fill(label, wrap)
        title = fig.suptitle(f"{old}\n{text}" if old else text, color="C3")
        if title.get_window_extent(renderer).width <= room:
            return


def fit_titles(fig, passes: int = 3) -> None:
    """Wrap each axes title that would reach past the figure's edges or over another axes
    (a colorbar), after the layout; again while a wrap moves the others (a few passes)."""
    texts = {ax: " ".join(ax.get_title().split()) for ax in fig.axes if ax.get_title()}
    wraps = {ax: len(text) for ax, text in texts.items()}
    for _ in range(passes):
        fig.draw_without_rendering()  # the layout places the axes (no pixels needed)
        renderer = fig.canvas.get_renderer()
        changed = False
        for ax, text in texts.items():
            while wraps[ax] > MIN_WRAP and _title_problems(fig, ax, renderer):
                wraps[ax] = max(MIN_WRAP, wraps[ax] - 4)
                ax.set_title(textwrap.fill(text, wraps[ax]))
                changed = True
        if not changed:
            return


def _title_problems(fig, ax, renderer) -> list[str]:
    """Whether `ax`'s title reaches past the figure's edges or over another axes (a colorbar)."""
    box = ax.title.get_window_extent(renderer)
    problems = []
    if box.x0 < LEGEND_MARGIN or box.x1 > fig.bbox.width - LEGEND_MARGIN:
        problems.append(f"the title of '{ax.get_title()}' reaches past the figure's edges")
    for other in fig.axes:
        if other is not ax and box.overlaps(other.get_window_extent(renderer)):
            problems.append(f"the title of '{ax.get_title()}' lies over another axes")
    return problems


def save(fig, path: Path, label: str = "", pdf: bool = True) -> Path:
    """`path` (PNG, 300 dpi) and, if `pdf`, the same name with .pdf (vector); closes the
    figure. Titles too wide for the figure are wrapped first."""
    path = Path(path)
    fit_titles(fig)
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


#: how far (pt) the paper's and Verma et al.'s Ur = 5 points are drawn left and right of Ur 5
REFERENCE_OFFSET = 7.0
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
        # both at Ur 5 with nearly the same amplitude, and vivsim's point between them:
        # drawn a few points to either side so that no marker hides another
        fig = ax.get_figure()
        ax.plot([5.0], [ref["paper"]["ur5"]["y_max"]], "r*", ms=8,
                transform=offset_copy(ax.transData, fig, x=-REFERENCE_OFFSET, units="points"),
                label="Ilbeigi et al. (2025), Ur 5")  # fmt: skip
        ax.plot([5.0], [ref["verma2022"]["ur5"]["y_max"]], "v", color="C1", ms=5,
                transform=offset_copy(ax.transData, fig, x=REFERENCE_OFFSET, units="points"),
                label="Verma et al. (2022), Ur 5")  # fmt: skip
    ax.set(xlabel="reduced velocity Ur = U / (f_n D)", ylabel="y_max / D")
    ax.set_ylim(bottom=0)
    ax.grid(True)


#: markers of error-bar caps and ticks: lines, not symbols, never 'hidden'
_CAP_MARKERS = {"_", "|", 0, 1, 2, 3, "None", "none", "", " ", None}


def layout_problems(fig, tolerance: float = 1.0) -> list[str]:
    """What of `fig` would not show in full once saved (the tests check every figure):
    a legend, an axes (with its labels) or any other artist reaching more than
    `tolerance` px past the canvas, and a filled marker drawn over the centre of another
    line's marker. Lays the figure out first; [] when all is well."""
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    problems = []

    def check(name: str, box) -> None:
        if (box.x0 < canvas.x0 - tolerance or box.y0 < canvas.y0 - tolerance
                or box.x1 > canvas.x1 + tolerance or box.y1 > canvas.y1 + tolerance):
            extents = ", ".join(f"{v:.1f}" for v in box.extents)
            problems.append(f"{name} reaches past the canvas: x0, y0, x1, y1 = {extents} px, "
                            f"the canvas {canvas.width:.0f} x {canvas.height:.0f}")  # fmt: skip

    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    for k, legend in enumerate(legends):
        check(f"legend {k}", legend.get_window_extent(renderer))
    for ax in fig.axes:
        check(f"axes '{ax.get_title() or ax.get_label()}'", ax.get_tightbbox(renderer))
        problems += hidden_markers(ax)
        if ax.get_title():
            problems += [p for p in _title_problems(fig, ax, renderer) if "over" in p]
    check("the figure's artists", fig.get_tightbbox(renderer).transformed(fig.dpi_scale_trans))
    return problems


def hidden_markers(ax) -> list[str]:
    """Filled markers of `ax` drawn over the centre of another line's marker that is no
    larger (a larger open marker around a filled one still shows)."""
    dpi = ax.get_figure().dpi
    points = []
    for line in ax.lines:
        if not line.get_visible() or line.get_marker() in _CAP_MARKERS:
            continue
        mfc = line.get_markerfacecolor()
        filled = line.get_fillstyle() != "none" and not (isinstance(mfc, str)
                                                         and mfc.lower() == "none")
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), dtype=float))
        points.append((line, xy[np.all(np.isfinite(xy), axis=1)],
                       0.5 * line.get_markersize() * dpi / 72.0, filled))
    problems = []
    for top, xy_top, radius, filled in points:
        for other, xy_other, other_radius, _ in points:
            if (other is top or not filled or other_radius > radius or not len(xy_top)
                    or not len(xy_other)):
                continue
            d = np.hypot(*(xy_top[:, None, :] - xy_other[None, :, :]).transpose(2, 0, 1))
            if np.any(d < radius):
                problems.append(f"in axes '{ax.get_title()}', the marker of line "
                                f"'{top.get_label()}' hides one of '{other.get_label()}'")
    return problems

"""Journal-ready figures (vivsim.style): single-column width, text >= 8 pt, legends off the
data, PNG at 300 dpi with a PDF beside it, for `vivsim plot`, the sweep and the report."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib.figure
import pytest
from conftest import WAKE_NN
from PIL import Image

from vivsim.batch.sweep import plot_sweep
from vivsim.common.reference import load_reference
from vivsim.output.result_file import Result
from vivsim.post import style
from vivsim.post.plots import plot_result
from vivsim.report import figures
from vivsim.scenario import load_text
from vivsim.simulation import runner

#: its module fixture is built once: every test of the module runs on one worker
pytestmark = pytest.mark.xdist_group("test_figures")


@pytest.fixture(scope="module")
def nn(tmp_path_factory):
    path, _, _ = runner.run(load_text(WAKE_NN), out=tmp_path_factory.mktemp("fig") / "nn.h5")
    return Result(path)


@pytest.fixture
def checked(monkeypatch):
    """Check every figure as it is saved; yields the list of checked figure sizes."""
    seen = []
    real = matplotlib.figure.Figure.savefig

    def savefig(fig, fname, *args, **kwargs):
        fig.canvas.draw()
        assert fig.get_figwidth() <= style.WIDTH + 1e-9
        for text in fig.findobj(matplotlib.text.Text):
            if text.get_text().strip() and text.get_visible():
                assert text.get_fontsize() >= style.FONT, (fname, text.get_text())
        assert style.layout_problems(fig) == [], fname  # nothing clipped or hidden
        renderer = fig.canvas.get_renderer()
        for legend in fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]:
            box = legend.get_window_extent(renderer)
            for ax in fig.axes:
                if ax.get_label() != "<colorbar>":
                    assert not box.overlaps(ax.get_window_extent(renderer)), fname
        seen.append(fig.get_size_inches())
        return real(fig, fname, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)
    return seen


@pytest.mark.slow

def test_plot_writes_styled_png_and_pdf(nn, tmp_path, checked):
    paths = plot_result(nn, tmp_path, pdf=True)
    pngs = [p for p in paths if p.suffix == ".png"]
    assert {p.with_suffix(".pdf") for p in pngs} <= set(paths) and len(pngs) == 5
    dpi = Image.open(pngs[0]).info["dpi"]
    assert round(dpi[0]) == style.DPI
    assert pngs[0].with_suffix(".pdf").read_bytes()[:4] == b"%PDF"
    assert len(checked) == 10  # PNG and PDF of each

@pytest.mark.slow

def test_sweep_figure_shows_literature_only_at_its_mass_ratio(tmp_path, checked):
    rows = [{"ur": u, "y_max_over_D": 0.5} for u in (4.0, 5.0, 6.0)]
    ref = load_reference()
    for m_star, expect in ((2.0, False), (2.56, True)):
        base = load_text(WAKE_NN.replace("mass: 1.571, stiffness: 2.48",
                                         f"mass_ratio: {m_star}, reduced_velocity: 5")).scenario
        path = plot_sweep(rows, tmp_path / f"s{m_star}.png", base)
        assert path.with_suffix(".pdf").exists()
        fig, ax = style.figure(3.0)
        style.amplitude_response(ax, {"v": ([5.0], [0.5], "ko")}, ref, m_star)
        labels = ax.get_legend_handles_labels()[1]
        assert any("literature" in x for x in labels) == expect, m_star
        style.plt.close(fig)


def test_layout_problems_finds_a_clipped_legend_and_a_hidden_marker():
    """The check itself: a legend wider than the figure and a filled marker over another
    are found; legend_below's legend of the same labels fits."""
    labels = ["a label far too long to fit a single column's width at eight points, " * 2]
    with style.styled():
        fig, ax = style.figure(2.0)
        ax.plot([0, 1], [0, 1], label=labels[0])
        fig.legend(loc="lower left", bbox_to_anchor=(0.0, 0.0))
        assert any("legend" in p for p in style.layout_problems(fig))
        fig.legends[0].remove()
        style.legend_below(fig)
        assert style.layout_problems(fig) == []
        ax.plot([0.5], [0.5], "r*", ms=8, label="star")
        ax.plot([0.5], [0.51], "v", ms=5, label="triangle")
        assert any("hides" in p for p in style.layout_problems(fig))
        style.plt.close(fig)


@pytest.mark.slow
def test_sweep_and_vorticity_figures_keep_every_artist_on_the_canvas(tmp_path, checked):
    """The report's amplitude response with vivsim's Ur = 5 point where the paper's and
    Verma et al.'s are (no marker hides another), and the vorticity panels (a colorbar)."""
    import numpy as np

    ref = load_reference()
    y5 = ref["verma2022"]["ur5"]["y_max"]
    rows = {k: [{"ur": u, "y_max_over_D": y5 * (1 - 0.1 * abs(u - 5))} for u in (4.0, 5.0, 6.0)]
            for k in ("2dof", "1dof")}  # fmt: skip
    figures.sweep(rows, ref, tmp_path / "fig2.png", "QUICK MODE: a long label " * 4)
    r, theta = np.linspace(0.5, 15.0, 24), np.linspace(0, 2 * np.pi, 32, endpoint=False)
    omega = np.sin(theta)[:, None] * np.exp(-r)[None, :] * 10
    res = SimpleNamespace(grid={"r": r, "theta": theta}, field_times=np.array([0.0, 1.0]),
                          field=lambda name, k: omega * (k + 1))  # fmt: skip
    panels = [("fixed cylinder", res, 0), ("free, highest snapshot: cylinder at y = 0.62 D", res, 1),
              ("free, lowest snapshot: cylinder at y = -0.62 D", res, 0)]  # the report's titles
    figures.vorticity(panels, tmp_path / "fig3.png")
    assert len(checked) == 4  # PNG and PDF of each, every one checked

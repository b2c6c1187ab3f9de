"""`vivsim report`, reduced: quick mode on the wake-oscillator model, a two-point sweep.

Checks every section heading, table (Markdown and CSV) and figure; that a second report
reruns nothing (the cache); that the tables' numbers are those of the run files' /summary;
and the report's own arithmetic (resampled SSE; the convergence order and its flags in
tests/test_report_metrics.py) on exact cases.
"""

from __future__ import annotations

import csv
import re
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from vivsim.cli import app
from vivsim.output.result_file import Result
from vivsim.report import SECTIONS, build_report, runs_validation
from vivsim.report import mode as report_mode
from vivsim.report import runs as report_runs
from vivsim.report.assemble import (
    KEPT_PREFIX,
    PROVENANCE_PREFIX,
    parse_methods,
    parse_sections,
    renumber,
    splice,
    split_appendix,
)
from vivsim.report.metrics import resampled_cost
from vivsim.report.prose import MAX_SENTENCES, sentences
from vivsim.scenario import load

#: its module fixture is built once: every test of the module runs on one worker
pytestmark = [pytest.mark.xdist_group("test_report"), pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
URS = [4.0, 5.0]
N_PLAIN = 3 + 8 + 2 * len(URS)  # three grids, the eight paper runs, two sweeps
# forced oscillation, the fixed cylinder at four more Re, the moving-body study (2 x 6)
N_PLAIN += len(runs_validation.FORCED_RATIOS) + len(runs_validation.REYNOLDS) - 1 + 2 * 6
# forked: the four network cases at one more seed (quick mode), the eight at half the CFL
N_FORKED = 4 * (len(report_mode.QUICK_SEEDS) - 1) + 8
N_RUNS = N_PLAIN + N_FORKED
ROBUSTNESS = ROOT / "results" / "robustness" / "draws.csv"
TABLES = ("table1_fixed", "table1_convergence", "table2_sweep", "table2_ur5", "table3_free",
          "table4_estimation", "table5_suppression", "table6_cost", "table7_controllability",
          "table8_timing", "table8_machine", "table9_timestep", "table11_forced",
          "table12_reynolds", "table13_study", "table14_calibration")  # fmt: skip
TABLES += ("table10_robustness",)  # the committed draws of `make robustness`
CONTROL_MAP = ROOT / "results" / "control_map" / "map.csv"
TABLES += ("table15_control_map", "table15_spot_checks")  # `make control-map`'s, committed
TABLES += ("table11_openfoam",)  # the committed OpenFOAM forced runs' (openfoam_actuation.json)
FIGURES = ("fig1_convergence", "fig2_sweep", "fig3_free_response", "fig3_orbit", "fig3_forces",
           "fig4_delta", "fig4_w_hat", "fig5_controlled", "fig6_nn_vs_smc",
           "fig13_study", "fig14_calibration", "fig15_control_map")  # fmt: skip


def _build(out: Path, progress=None) -> Path:
    return build_report(out, quick=True, jobs=1, scheduler=None, scenarios=SCENARIOS,
                        progress=progress, models="wake", urs=URS,
                        robustness=ROBUSTNESS, control_map=CONTROL_MAP)  # fmt: skip


#: figure file name -> (its size in inches, vivsim.post.style.layout_problems at saving),
#: recorded while the module fixture builds the report
SAVED: dict[str, tuple] = {}


def _style_problems(fig) -> list[str]:
    """The house style of a figure (vivsim.post.style): at most the column width, no text
    below the style's font size, no legend over a plot's axes (on the figure's layout as
    style.layout_problems has just drawn it)."""
    import matplotlib.text

    from vivsim.post import style

    problems = [] if fig.get_figwidth() <= style.WIDTH + 1e-9 else ["wider than WIDTH"]
    problems += [f"font {t.get_fontsize()} < {style.FONT}: {t.get_text()!r}"
                 for t in fig.findobj(matplotlib.text.Text)
                 if t.get_text().strip() and t.get_visible() and t.get_fontsize() < style.FONT]
    renderer = fig.canvas.get_renderer()
    for legend in fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]:
        box = legend.get_window_extent(renderer)
        problems += [f"legend over axes {ax.get_label()!r}" for ax in fig.axes
                     if ax.get_label() != "<colorbar>"
                     and box.overlaps(ax.get_window_extent(renderer))]
    return problems


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    import matplotlib.figure

    from vivsim.post import style

    out = tmp_path_factory.mktemp("report")
    calls = []
    real = matplotlib.figure.Figure.savefig

    def savefig(fig, fname, *args, **kwargs):
        assert kwargs.get("bbox_inches") is None
        assert matplotlib.rcParams["savefig.bbox"] in (None, "standard")
        name = Path(fname)
        png = SAVED.get(name.with_suffix(".png").name)
        if name.suffix == ".pdf" and png is not None and png[2] is fig:  # checked as its PNG
            SAVED[name.name] = png
        else:  # layout_problems draws the figure; _style_problems reads that layout
            SAVED[name.name] = (tuple(fig.get_size_inches()),
                                style.layout_problems(fig) + _style_problems(fig), fig)
        return real(fig, fname, *args, **kwargs)

    start = time.perf_counter()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(matplotlib.figure.Figure, "savefig", savefig)
        path = _build(out, lambda done, total: calls.append((done, total)))
    return out, path, time.perf_counter() - start, calls


def _csv(out: Path, stem: str) -> list[dict]:
    with open(out / f"{stem}.csv", newline="") as f:
        return list(csv.DictReader(f))


def _summary(out: Path, run: str) -> dict:
    return {k: v if isinstance(v, str) else float(v)
            for k, v in Result(out / "runs" / f"{run}.h5").summary.items()}  # fmt: skip


def test_every_section_table_and_figure_is_written(report):
    out, path, wall, calls = report
    assert path == out / "REPORT.md"
    text = path.read_text()
    positions = [text.index(s.heading(n)) for n, s in enumerate(SECTIONS, start=1)]
    assert positions == sorted(positions), "sections out of order"
    assert "QUICK MODE" in text.split("## 1.")[0], "quick mode not labelled at the top"
    captions = re.findall(r"^\*\*Table \d+\..*$|^\*Figure \d+\..*$", text, flags=re.M)
    assert len(captions) == len(TABLES) + len(FIGURES)
    assert all("[QUICK MODE, wake-oscillator model]" in c for c in captions)
    for stem in TABLES:
        assert f"({stem}.csv)" in text and len(_csv(out, stem)) >= 1, stem
    assert text.count("| --- |") >= len(TABLES)
    for stem in FIGURES:
        png = out / f"{stem}.png"
        assert png.stat().st_size > 10_000 and f"]({stem}.png)" in text, stem
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "no field snapshots" in text  # the wake model has no fields, and the report says so
    assert calls and calls[-1][0] == calls[-1][1] == N_RUNS


def test_second_report_reuses_every_run(report, monkeypatch):
    out, _, _, _ = report
    seen = []

    def recording(*args, **kwargs):
        results = real(*args, **kwargs)
        seen.extend(results)
        return results

    def recording_forked(*args, **kwargs):
        groups = real_forked(*args, **kwargs)
        for g in groups:
            seen.extend(g)
        return groups

    real, real_forked = report_runs.run_many, report_runs.run_forked
    monkeypatch.setattr(report_runs, "run_many", recording)
    monkeypatch.setattr(report_runs, "run_forked", recording_forked)
    mtimes = {p: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")}
    # section 8 (the run times) reads every run: the whole plan, without redrawing figures
    build_report(out, quick=True, jobs=1, scheduler=None, scenarios=SCENARIOS,
                 models="wake", urs=URS, sections=[8], robustness=ROBUSTNESS)  # fmt: skip
    assert len(seen) == N_RUNS
    assert all(r.ok and r.reused for r in seen), [r.name for r in seen if not r.reused]
    assert {p: p.stat().st_mtime_ns for p in mtimes} == mtimes
    assert {row["status"] for row in _csv(out, "table8_timing")} == {"reused"}


def test_table_numbers_are_the_run_files_summaries(report):
    out = report[0]
    close = dict(rel=1e-5, abs=1e-12)
    for row in _csv(out, "table5_suppression"):
        for run_key, y_key, s_key in (("run", "y_max", "suppression"),
                                      ("run_uncertain", "y_max_uncertain",
                                       "suppression_uncertain")):  # fmt: skip
            s = _summary(out, row[run_key])
            key = "y_max" if row["method"] == "free vibration" else "y_max_controlled"
            assert float(row[y_key]) == pytest.approx(s[key], **close)
            if row["method"] != "free vibration":  # against the matching free run
                free = _summary(out, "paper-free" + ("-uncertain" if "unc" in y_key else ""))
                expected = 100 * (1 - s[key] / free["y_max"])
                assert float(row[s_key]) == pytest.approx(expected, rel=1e-4)
    rows3 = _csv(out, "table3_free")
    assert [r["run"] for r in rows3].count("paper-free-uncertain") == 2  # before and after
    for row in rows3:
        if row["run"] == "paper-free-uncertain":
            continue  # its two windows are not the summary's window (checked below)
        s = _summary(out, row["run"])
        for key in ("y_max", "x_amplitude", "cd_mean", "cl_amplitude", "strouhal"):
            assert float(row[key]) == pytest.approx(s[key], **close), (row["run"], key)
    before, after = (r for r in rows3 if r["run"] == "paper-free-uncertain")
    res = Result(out / "runs" / "paper-free-uncertain.h5")
    t_unc = load(SCENARIOS / "paper-free-uncertain.yaml").scenario.uncertainty.start
    t_unc = 35.0 if "QUICK" in (out / "REPORT.md").read_text() else t_unc  # quick mode's time
    ts = res.timeseries
    for row, w in ((before, ts["t"] <= t_unc), (after, ts["t"] >= t_unc + 20.0)):
        assert float(row["y_max"]) <= np.abs(ts["y"][w]).max() * (1 + 1e-5)  # CSV: 6 digits
        assert float(row["y_max"]) >= 0.5 * np.abs(ts["y"][w]).max()
    for row in _csv(out, "table6_cost"):
        if row["run"]:
            s = _summary(out, row["run"])
            for key in ("sse", "mse", "rmse", "mae"):
                assert float(row[key]) == pytest.approx(s[key], **close)
    fixed = _summary(out, "fixed-re150")
    keys = {"mean C_D": "cd_mean", "C_L amplitude": "cl_amplitude", "St": "strouhal"}
    for row in _csv(out, "table1_fixed"):
        assert float(row["vivsim"]) == pytest.approx(fixed[keys[row["quantity"]]], **close)
    for row in _csv(out, "table2_sweep"):
        s = _summary(out, f"validation-2dof-ur{float(row['ur']):05.2f}")
        assert float(row["y_max_2dof"]) == pytest.approx(s["y_max"], **close)


def test_quick_mode_shortens_and_full_mode_keeps_the_scenarios():
    loaded = load(SCENARIOS / "paper-nn-composite-uncertain.yaml")
    quick = report_mode.prepare(loaded, report_mode.resolve_mode(True, None, None))
    s = quick.scenario
    assert (s.time.end, s.controller.start, s.uncertainty.start) == (60.0, 30.0, 35.0)
    assert (s.fluid.grid.n_theta, s.fluid.grid.n_r, s.fluid.grid.r_outer) == (64, 48, 15.0)
    full = report_mode.prepare(loaded, report_mode.resolve_mode(False, None, None))
    assert full.content_hash == loaded.content_hash  # the full report runs them as written
    plan = report_runs.plan_runs(SCENARIOS, report_mode.resolve_mode(False, None, None))
    assert plan.mode.urs == tuple(3.0 + 0.5 * k for k in range(13))
    grids = [plan.points[n].scenario.fluid.grid for n in plan.grids.values()]
    assert [(g.n_theta, g.n_r) for g in grids] == [(168, 116), (256, 176), (384, 264)]


def test_convergence_table_flags_grid_free_values(report):
    """The wake model has no grid: the three values agree to round-off, so the table gives
    no order, Richardson value or GCI (the arithmetic: tests/test_report_metrics.py)."""
    out = report[0]
    rows = _csv(out, "table1_convergence")
    assert [r["quantity"] for r in rows] == ["mean C_D", "C_L amplitude", "St"]
    for row in rows:
        assert row["convergence"] == "round-off", row
        assert row["order"] == row["richardson"] == row["gci_fine_percent"] == "nan"
    assert "No order, Richardson value or GCI is given for" in (out / "REPORT.md").read_text()


def test_validation_sections_render_and_say_the_wake_model_has_no_grid(report):
    """Sections 11-13 (forced oscillation, the Re table, the moving-body study) render on
    the wake model; the study's grid rows are flagged and the captions say 'no grid'."""
    out = report[0]
    text = (out / "REPORT.md").read_text()
    forced = _csv(out, "table11_forced")
    assert [float(r["ratio"]) for r in forced] == list(runs_validation.FORCED_RATIOS)
    for row in forced:
        s = _summary(out, row["run"])
        assert float(row["cd_mean"]) == pytest.approx(s["cd_mean"], rel=1e-5)
        assert float(row["cl_rms"]) == pytest.approx(s["cl_rms"], rel=1e-5)
        assert row["cd_status"] in ("inside", "outside")
    assert [float(r["re"]) for r in _csv(out, "table12_reynolds")] == list(runs_validation.REYNOLDS)
    study = _csv(out, "table13_study")
    grid_rows = [r for r in study if r["study"].startswith("grid")]
    assert len(grid_rows) == 6 and all(r["order"] == "nan" for r in grid_rows)
    section13 = text.split("## 13.")[1]
    assert "no grid" in section13 and "within 1 %" in section13


def test_sse_resampled_at_the_papers_time_step():
    t = np.arange(0, 200.0 + 1e-9, 0.05)
    ts = {"t": t, "y": np.full_like(t, 0.1)}
    cost = resampled_cost(ts, start=100.0)
    assert cost["samples"] == 501  # t = 100, 100.2, ..., 200
    assert cost["sse"] == pytest.approx(501 * 0.01)
    assert cost["mse"] == pytest.approx(0.01) and cost["mae"] == pytest.approx(0.1)


def test_every_figure_is_a_300_dpi_png_with_a_pdf_beside_it(report):
    from PIL import Image

    out = report[0]
    for stem in FIGURES:
        assert (out / f"{stem}.pdf").read_bytes()[:4] == b"%PDF", stem
        assert round(Image.open(out / f"{stem}.png").info["dpi"][0]) == 300, stem


def test_openings_and_captions_have_three_sentences_at_most(report):
    """Each section opens with at most three sentences (vivsim.report.prose) and each caption,
    its title included, has at most three; what they leave out is in the Methods appendix."""
    text = (report[0] / "REPORT.md").read_text()
    body, appendix = split_appendix(text)
    header, sections = parse_sections(text)
    for n, section in sections.items():
        opening = section.split("\n\n")[1]  # the paragraph after the heading
        assert not opening.startswith(("**Table", "*Figure", "![", "|")), (n, opening)
        assert 1 <= sentences(opening) <= MAX_SENTENCES, (n, opening)
    captions = [p for p in body.split("\n\n") if re.match(r"\*{1,2}(Table|Figure) \d+\.", p)]
    assert len(captions) == len(TABLES) + len(FIGURES)
    long = [(sentences(c), c) for c in captions if sentences(c) > MAX_SENTENCES]
    assert not long, long
    methods = parse_methods(text)
    assert list(methods) == sorted(methods) and set(methods) <= set(sections)
    assert "Metric windows" in appendix and "Metric windows" not in header
    assert "[Methods](#methods)" in header
    for stem in TABLES + FIGURES:  # every moved procedure names its table or figure
        if f"]({stem}." in appendix:
            assert f"]({stem}." in body, stem
    assert "bisected down to" in methods[14] and "bisected" not in sections[14]


def test_every_report_figure_keeps_its_artists_on_the_canvas(report):
    """No legend, axes or marker of a report figure is clipped or hidden, in the PNG and the
    PDF alike: checked at each save of the fixture's report (vivsim.post.style.
    layout_problems, 1 px of slack, and the house style: width, fonts, no legend over a
    plot), and each file has the figure's own size (nothing cropped at saving)."""
    from PIL import Image

    from vivsim.post import style

    out = report[0]
    for stem in FIGURES:
        (w, h), problems, _ = SAVED[f"{stem}.png"]
        assert problems == [] and SAVED[f"{stem}.pdf"][1] == [], (stem, problems)
        size = Image.open(out / f"{stem}.png").size
        assert abs(size[0] - w * style.DPI) <= 1 and abs(size[1] - h * style.DPI) <= 1, stem
        box = re.search(rb"/MediaBox\s*\[\s*0 0 ([\d.]+) ([\d.]+)\s*\]",
                        (out / f"{stem}.pdf").read_bytes())  # fmt: skip
        assert box and abs(float(box[1]) - 72 * w) < 0.5 and abs(float(box[2]) - 72 * h) < 0.5


# ---------------------------------------------------------------- --sections
def _captions(text: str, kind: str) -> list[int]:
    return [int(n) for n in re.findall(rf"^\*{{1,2}}{kind} (\d+)\.", text, flags=re.M)]


def test_partial_regeneration_runs_only_its_sections_runs(report, tmp_path, monkeypatch):
    out = tmp_path / "copy"
    shutil.copytree(report[0], out)
    before = parse_sections((out / "REPORT.md").read_text())[1]
    methods_before = parse_methods((out / "REPORT.md").read_text())
    asked = []
    real = report_runs.run_many

    def recording(points, *args, **kwargs):
        asked.extend(p.scenario.name for p in points)
        return real(points, *args, **kwargs)

    monkeypatch.setattr(report_runs, "run_many", recording)
    build_report(out, quick=True, jobs=1, scenarios=SCENARIOS, models="wake", urs=URS,
                 sections=[12, 14])  # fmt: skip
    plan = report_runs.plan_runs(SCENARIOS, report_mode.resolve_mode(True, "wake", URS))
    assert sorted(asked) == sorted(plan.reynolds.values())  # section 14 reads no run
    assert len(asked) < N_RUNS
    text = (out / "REPORT.md").read_text()
    header, after = parse_sections(text)
    assert "Partly regenerated" in header and "sections 12, 14 were generated now" in header
    assert list(after) == list(range(1, len(SECTIONS) + 1))
    for n in (12, 14):
        assert PROVENANCE_PREFIX in after[n] and "solver revision `" in after[n]
    for n in set(after) - {12, 14}:  # kept, word for word, with their own provenance
        assert after[n] == before[n]
    # the Methods appendix: the regenerated sections' parts new, the others' kept
    methods = parse_methods(text)
    assert methods.keys() == methods_before.keys() and list(methods) == sorted(methods)
    assert all(methods[n] == methods_before[n] for n in set(methods) - {12, 14})
    assert all(methods[n].startswith(f"### Methods of section {n}: ") for n in methods)
    assert text.count("## Methods\n") == 1 and split_appendix(text)[1].startswith("## Methods")
    assert _captions(text, "Table") == list(range(1, len(_captions(text, "Table")) + 1))
    assert _captions(text, "Figure") == list(range(1, len(_captions(text, "Figure")) + 1))


def test_a_kept_section_without_provenance_is_labelled_once():
    old = ("# r\n\nGenerated 2026-12-14 02:42 by vivsim 0.1.0 from x.\n\n## 1. A\n\n"
           "**Table 7. t.** c\n\n## 2. B\n\n**Table 9. u.** d\n")  # fmt: skip
    merged, kept = splice(old, {2: "## 2. B\n\n**Table 1. new.** e\n"})
    assert kept == [1] and merged[1].count(KEPT_PREFIX + "2026-12-14 02:42") == 1
    again, _ = splice("# r\n\n" + "\n".join(merged.values()), {2: merged[2]})
    assert again[1].count(KEPT_PREFIX) == 1  # not labelled a second time
    assert _captions(renumber("\n".join(merged.values())), "Table") == [1, 2]


@pytest.mark.parametrize("arg, needle", [(str(len(SECTIONS) + 1),
                                          f"{len(SECTIONS) + 1} is not a section"),
                                         ("two", "'two' is not allowed")])
def test_bad_sections_are_one_line_errors(report, arg, needle):
    result = CliRunner().invoke(app, ["report", "--out", str(report[0]), "--quick", "--sections",
                                      arg, "-q"])  # fmt: skip
    assert result.exit_code == 2, result.output
    assert needle in result.output and "Traceback" not in result.output


def test_sections_need_an_existing_report(tmp_path):
    result = CliRunner().invoke(app, ["report", "--out", str(tmp_path), "--quick",
                                      "--sections", "14", "-q"])  # fmt: skip
    assert result.exit_code == 2 and "without --sections first" in result.output


def test_one_dof_conclusion_is_decided_by_the_numbers():
    """Section 2's OpenFOAM sentence states the conclusion only when both codes lie above
    the literature's range and agree within CODES_AGREE (reference.yaml values)."""
    from types import SimpleNamespace

    from vivsim.common.reference import load_reference
    from vivsim.report.sections_flow import CODES_AGREE, _openfoam_one_dof

    ctx = SimpleNamespace(ref=load_reference())
    of = ctx.ref["openfoam"]["one_dof_re150"]["y_max"]
    above = _openfoam_one_dof(ctx, [{"ur": 5.0, "y_max_over_D": of * (1 - CODES_AGREE / 2)}])
    assert "both lie above" in above and sentences(above) == 1  # one sentence of an opening
    far = _openfoam_one_dof(ctx, [{"ur": 5.0, "y_max_over_D": of * (1 - 2 * CODES_AGREE)}])
    inside = _openfoam_one_dof(ctx, [{"ur": 5.0, "y_max_over_D": 0.50}])
    assert "OpenFOAM" in far and "both lie above" not in far + inside

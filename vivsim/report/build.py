"""`vivsim report`: every table and figure of the report, from the scenarios, cached.

    build_report(target, quick, jobs, scheduler, scenarios, progress) -> target/REPORT.md

Runs go to `target/runs/` through vivsim.batch.sweep.run_many (worker processes or Dask),
which reuses a file whose scenario hash and solver version match: a second report with
nothing changed reruns nothing. Tables are written as Markdown into REPORT.md and as CSV
beside it, figures as PNG (300 dpi) with a vector PDF beside each (vivsim.post.style).
`quick=True` runs coarse, short versions of the same scenarios (vivsim.report.mode);
`models='wake'` (or VIVSIM_REPORT_MODEL=wake) swaps every scenario to the wake-oscillator
model, for tests and for a look at the control part in seconds.

Each section opens with at most three sentences on what its numbers show, and each caption
has at most three (vivsim.report.prose); windows, definitions and logs go to the Methods
appendix at the end, one subsection per section (vivsim.report.assemble).
"""

from __future__ import annotations

import datetime as _dt
import os
import time
from pathlib import Path

from vivsim._version import __version__
from vivsim.common.errors import ScenarioError, one_line
from vivsim.common.paths import check_folder, check_parents
from vivsim.common.reference import load_reference
from vivsim.output.provenance import solver_revision
from vivsim.post.metrics import CONTROLLED_WINDOW_DELAY
from vivsim.report.assemble import (
    appendix,
    methods_block,
    renumber,
    section_stamp,
    splice,
    splice_methods,
)
from vivsim.report.context import Context
from vivsim.report.mode import resolve_mode
from vivsim.report.runs import execute, plan_runs
from vivsim.report.sections import SECTIONS, restrict

#: the randomised robustness benchmark's draws (`make robustness` writes them; relative to
#: the working directory, or `vivsim report --robustness FILE`)
ROBUSTNESS = Path("results/robustness/draws.csv")
#: the controllers' suppression maps (`make control-map` writes them; relative to the
#: working directory)
CONTROL_MAP = Path("results/control_map/map.csv")

def build_report(
    target: Path,
    quick: bool = False,
    jobs: int | None = None,
    scheduler: str | None = None,
    scenarios: Path = Path("scenarios"),
    progress=None,
    models: str | None = None,
    urs: list[float] | None = None,
    sections: list[int] | None = None,
    robustness: Path | None = None,
    control_map: Path | None = None,
) -> Path:
    """Run (or reuse) every run the report needs and write target/REPORT.md; returns its path.

    models: None (each scenario's own fluid model), 'wake' or 'navier-stokes' to swap every
    scenario to one model; defaults to the VIVSIM_REPORT_MODEL environment variable.
    urs: the sweep's reduced velocities (default 3..9 step 0.5, quick: whole numbers).
    sections: regenerate only these (numbers of SECTIONS), with only the runs they read,
    into the existing target/REPORT.md (vivsim.report.assemble); None: all of them.
    robustness: the draws of the randomised benchmark (default ROBUSTNESS).
    control_map: the suppression maps' map.csv (default CONTROL_MAP; section 15 says when
    it is missing).
    """
    start = time.perf_counter()
    target = Path(target)
    numbers = sorted(set(sections)) if sections else list(range(1, len(SECTIONS) + 1))
    check_target(target)  # every argument checked before anything is created
    old = _existing_report(target, sections)
    if robustness is not None and not Path(robustness).is_file():
        raise ScenarioError(f"--robustness: '{one_line(robustness)}' is not a file; give the "
                            "draws.csv that `make robustness` writes")  # fmt: skip
    mode = resolve_mode(quick, models, urs)
    plan = plan_runs(Path(scenarios), mode)  # all scenarios validated before anything runs
    robustness = ROBUSTNESS if robustness is None else Path(robustness)
    target.mkdir(parents=True, exist_ok=True)
    (target / MARKER).write_text(f"vivsim {__version__}: this folder holds a vivsim report\n")
    runs = execute(restrict(plan, numbers), target / "runs", jobs, scheduler, progress)
    ctx = Context(target, plan, runs, mode, load_reference(), started=start,
                  robustness=robustness,
                  control_map=CONTROL_MAP if control_map is None else Path(control_map))
    now = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    stamp = section_stamp(now, __version__, solver_revision())
    new, methods = {}, {}
    for n in numbers:  # a section and its part of the Methods appendix, written together
        new[n] = _section(n, ctx) + "\n\n" + stamp
        methods[n] = methods_block(n, SECTIONS[n - 1].title, ctx.take_methods())
    kept = []
    if old is not None:
        new, kept = splice(old, new)
        methods = splice_methods(old, methods)
    text = _header(ctx, Path(scenarios), now, numbers if old is not None else None, kept)
    text += "\n" + "\n".join(new.values()) + "\n" + appendix(_definitions(), methods)
    text = renumber(text)
    path = target / "REPORT.md"
    tmp = path.with_name(f"REPORT.md.tmp{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)  # a reader never sees half a report
    return path


def _section(number: int, ctx: Context) -> str:
    section = SECTIONS[number - 1]
    ctx.take_methods()  # nothing of another section's
    return section.heading(number) + "\n\n" + section.write(ctx).rstrip("\n")


#: the file that marks a folder as holding a vivsim report (`vivsim report` writes into
#: such a folder, an empty one, or a new one only)
MARKER = ".vivsim-report"
#: the first line of every REPORT.md vivsim writes (a report of an older version, without
#: the marker, is recognised by it)
HEADING = "# vivsim report"


def check_target(target: Path) -> None:
    """ScenarioError unless `target` is absent, an empty folder or one of a vivsim report:
    a report never replaces a user's own REPORT.md or writes among their files."""
    target = Path(target)
    shown = one_line(target)
    check_parents(target, "--out")
    if not target.exists():
        return
    check_folder(target, "--out", "the report writes")
    if (target / MARKER).is_file() or not any(target.iterdir()):
        return
    report = target / "REPORT.md"
    try:
        first = report.read_text(encoding="utf-8").split("\n", 1)[0] if report.is_file() else ""
    except (OSError, UnicodeDecodeError):
        first = ""
    if not first.startswith(HEADING):
        raise ScenarioError(
            f"--out: '{shown}' holds other files and no vivsim report, which is not allowed: "
            "give an empty or a new folder, or one that a vivsim report wrote")


def _existing_report(target: Path, sections: list[int] | None) -> str | None:
    """The REPORT.md that `sections` update (None for a whole report)."""
    if not sections:
        return None
    bad = [n for n in sections if not 1 <= n <= len(SECTIONS)]
    if bad:
        raise ScenarioError(f"--sections: {bad[0]} is not a section of the report: allowed "
                            f"1-{len(SECTIONS)}")  # fmt: skip
    path = Path(target) / "REPORT.md"
    if not path.is_file():
        raise ScenarioError(f"--sections: there is no {path} to update; run `vivsim report` "
                            f"without --sections first")  # fmt: skip
    return path.read_text(encoding="utf-8")


def _header(ctx: Context, scenarios: Path, now: str, updated: list[int] | None = None,
            kept: list[int] | None = None) -> str:
    cite = " ".join(ctx.ref["paper"]["citation"].split())
    lines = [
        "# vivsim report: VIV of a spring-mounted cylinder and its active control\n",
        f"Generated {now} by vivsim {__version__} from the scenarios in `{scenarios}`; it "
        f"reproduces {cite}.\n",
    ]
    if updated is not None:
        lines.append(
            f"> **Partly regenerated** (`vivsim report --sections`): {_sections(updated)} "
            f"generated now; {_sections(kept or [])} kept as they were. Each section's last "
            "line gives the date and solver revision that produced it; `vivsim report` "
            "without --sections regenerates all of them.\n"
        )
    if ctx.mode.label:
        lines.append(
            f"> **{ctx.mode.label}.** "
            "Every number and figure below comes from these reduced runs, not from the "
            "scenarios as written; they show that the pipeline works and the trends, not "
            "converged values. Run `vivsim report` without `--quick` for the real report.\n"
        )
    failed = [r for r in ctx.runs.values() if not r.ok]
    reused = sum(r.point.reused for r in ctx.runs.values())
    lines.append(
        f"{len(ctx.runs)} runs{' for the regenerated sections' if updated else ''} "
        f"({reused} reused from `runs/`, {len(failed)} failed). Lengths are in D = 1 m, times "
        f"in D/U = 1 s; each section opens with what it shows, and the metric windows, "
        f"definitions and procedures are in [Methods](#methods) at the end.\n"
    )
    for r in failed:
        lines.append(f"- run `{r.name}` failed: {r.point.error.splitlines()[0][:300]}")
    return "\n".join(lines) + "\n"


def _definitions() -> str:
    """The Methods of the whole report: the metric windows every section uses."""
    return (
        "Metric windows (vivsim.post.metrics): free-vibration y_max is the largest |y| after "
        "the amplitude has saturated (95 % of its final envelope), up to the controller's "
        f"start; a controlled run's y_max is the largest |y| from {CONTROLLED_WINDOW_DELAY:g} s "
        "after the controller starts to the end; SSE, MSE, RMSE and MAE are of y against "
        "y_d = 0 over [controller start, end]. Lengths are in D = 1 m, times in D/U = 1 s. "
        "Each section's opening and captions state only what the numbers they cite decide, "
        "through the thresholds named in that section's Methods."
    )


def _sections(numbers: list[int]) -> str:
    """'section 2 was', 'sections 1, 3 were', 'no section was'."""
    if not numbers:
        return "no section was"
    return (f"section {numbers[0]} was" if len(numbers) == 1 else
            f"sections {', '.join(str(n) for n in numbers)} were")  # fmt: skip

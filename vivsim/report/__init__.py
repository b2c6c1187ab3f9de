"""`vivsim report`: every table and figure of the report, from the scenarios, cached.

    build_report(target, quick, jobs, scheduler, scenarios, progress) -> target/REPORT.md

Runs go to `target/runs/` through vivsim.sweep.run_many (worker processes or Dask), which
reuses a file whose scenario hash and solver version match: a second report with nothing
changed reruns nothing. Tables are written as Markdown into REPORT.md and as CSV beside it,
figures as PNG (300 dpi) with a vector PDF beside each (vivsim.style). `quick=True` runs
coarse, short versions of the same scenarios (vivsim.report.runs); `models='wake'` (or
VIVSIM_REPORT_MODEL=wake) swaps every scenario to the wake-oscillator model, for tests and
for a look at the control part in seconds.
"""

from __future__ import annotations

import datetime as _dt
import os
import time
from pathlib import Path

from vivsim._version import __version__
from vivsim.common.errors import ScenarioError
from vivsim.common.reference import load_reference
from vivsim.output.provenance import solver_revision
from vivsim.post.metrics import CONTROLLED_WINDOW_DELAY
from vivsim.report.assemble import provenance, renumber, splice
from vivsim.report.context import Context
from vivsim.report.runs import execute, plan_runs, resolve_mode, restrict
from vivsim.report.sections_control import section4, section5, section6, section7
from vivsim.report.sections_flow import section1, section2
from vivsim.report.sections_free import section3
from vivsim.report.sections_study import section9, section10
from vivsim.report.sections_validation import section11, section12, section13
from vivsim.report.sections_workbench import section14
from vivsim.report.timing import section8

__all__ = ["build_report", "SECTIONS"]

#: the section headings, in order (tests check every one is written)
SECTIONS = (
    "## 1. Fixed cylinder at Re = 150",
    "## 2. Validation sweep: amplitude response at m* = 2.56",
    "## 3. Free vibration without and with uncertainty",
    "## 4. Uncertainty estimate and network weights",
    "## 5. Suppression of the vibration",
    "## 6. NN composite learning against sliding-mode control",
    "## 7. Controllability along the controlled runs",
    "## 8. Run times and the machine",
    "## 9. Time-step study of the paper's cases",
    "## 10. Randomised robustness benchmark",
    "## 11. Forced oscillation",
    "## 12. Fixed cylinder over Re = 60-200",
    "## 13. Moving-body convergence study (Re 150, m* = 2.56, Ur = 5)",
    "## 14. Calibrated wake oscillator (`vivsim calibrate`)",
)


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
) -> Path:
    """Run (or reuse) every run the report needs and write target/REPORT.md; returns its path.

    models: None (each scenario's own fluid model), 'wake' or 'navier-stokes' to swap every
    scenario to one model; defaults to the VIVSIM_REPORT_MODEL environment variable.
    urs: the sweep's reduced velocities (default 3..9 step 0.5, quick: whole numbers).
    sections: regenerate only these (numbers of SECTIONS), with only the runs they read,
    into the existing target/REPORT.md (vivsim.report.assemble); None: all of them.
    """
    start = time.perf_counter()
    target = Path(target)
    numbers = sorted(set(sections)) if sections else list(range(1, len(SECTIONS) + 1))
    old = _existing_report(target, sections)
    target.mkdir(parents=True, exist_ok=True)
    mode = resolve_mode(quick, models, urs)
    plan = plan_runs(Path(scenarios), mode)  # all scenarios validated before anything runs
    runs = execute(restrict(plan, numbers), target / "runs", jobs, scheduler, progress)
    ctx = Context(target, plan, runs, mode, load_reference())
    benchmarks = Path(scenarios).resolve().parent / "benchmarks"
    writers = {
        1: section1, 2: section2, 3: section3, 4: section4, 5: section5, 6: section6,
        7: section7, 8: lambda c: section8(c, time.perf_counter() - start), 9: section9,
        10: lambda c: section10(c, benchmarks), 11: section11, 12: section12,
        13: section13, 14: section14,
    }  # fmt: skip
    now = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    stamp = provenance(now, __version__, solver_revision())
    new = {n: writers[n](ctx).rstrip("\n") + "\n\n" + stamp for n in numbers}
    kept = []
    if old is not None:
        new, kept = splice(old, new)
    text = _header(ctx, Path(scenarios), now, numbers if old is not None else None, kept)
    text = renumber(text + "\n" + "\n".join(new.values()))
    path = target / "REPORT.md"
    tmp = path.with_name(f"REPORT.md.tmp{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)  # a reader never sees half a report
    return path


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
        f"({reused} reused from `runs/`, {len(failed)} failed). Metric "
        f"windows (vivsim.analysis): free-vibration y_max is the largest |y| after the "
        f"amplitude has saturated (95 % of its final envelope), up to the controller's start; a "
        f"controlled run's y_max is the largest |y| from {CONTROLLED_WINDOW_DELAY:g} s after "
        f"the controller starts to the end; SSE, MSE, RMSE and MAE are of y against y_d = 0 "
        f"over [controller start, end]. Lengths are in D = 1 m, times in D/U = 1 s.\n"
    )
    for r in failed:
        lines.append(f"- run `{r.name}` failed: {r.point.error.splitlines()[0][:300]}")
    return "\n".join(lines) + "\n"


def _sections(numbers: list[int]) -> str:
    """'section 2 was', 'sections 1, 3 were', 'no section was'."""
    if not numbers:
        return "no section was"
    return (f"section {numbers[0]} was" if len(numbers) == 1 else
            f"sections {', '.join(str(n) for n in numbers)} were")  # fmt: skip

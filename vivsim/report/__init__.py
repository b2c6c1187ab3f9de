"""`vivsim report`: every table and figure of the report, from the scenarios, cached.

    build_report(target, quick, jobs, scheduler, scenarios, progress) -> target/REPORT.md

Runs go to `target/runs/` through vivsim.batch.sweep.run_many (worker processes or Dask), which
reuses a file whose scenario hash and solver version match: a second report with nothing
changed reruns nothing. Tables are written as Markdown into REPORT.md and as CSV beside it,
figures as PNG (300 dpi) with a vector PDF beside each (vivsim.post.style). `quick=True` runs
coarse, short versions of the same scenarios (vivsim.report.runs); `models='wake'` (or
VIVSIM_REPORT_MODEL=wake) swaps every scenario to the wake-oscillator model, for tests and
for a look at the control part in seconds.

Each section opens with at most three sentences on what its numbers show, and each caption
has at most three (vivsim.report.prose); windows, definitions and logs go to the Methods
appendix at the end, one subsection per section (vivsim.report.assemble).
"""

from vivsim.report.build import build_report
from vivsim.report.sections import SECTIONS

__all__ = ["SECTIONS", "build_report"]

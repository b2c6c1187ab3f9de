"""The documentation site builds with `mkdocs build --strict` (every warning an error: a
broken link, a page missing from the nav, an API docstring that does not render), and
the pages that the hook adds from results/ (the report, the benchmarks) are in it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_site_builds_strict_with_the_report_and_the_api(tmp_path):
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet", "--site-dir", str(site)],
        cwd=ROOT, capture_output=True, text=True, timeout=300, env=env)  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    for page in ("index.html", "scenarios/index.html", "conventions/index.html",
                 "validation/report/index.html", "performance/results/index.html",
                 "reference/api/index.html", "tutorials/controller-plugin/index.html"):
        assert (site / page).is_file(), page
    if (ROOT / "results" / "REPORT.md").is_file():  # a checkout where the report exists
        report = (site / "validation" / "report" / "index.html").read_text(encoding="utf-8")
        assert 'src="../fig2_sweep.png"' in report and (site / "validation/fig2_sweep.png").is_file()
        assert (site / "validation" / "table2_sweep.csv").is_file()
    api = (site / "reference" / "api" / "index.html").read_text(encoding="utf-8")
    assert "vivsim.api.run" in api and "vivsim.api.load" in api
    assert not (ROOT / "results" / "validation" / "report.md").exists()  # nothing written there

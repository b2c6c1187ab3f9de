"""mkdocs hook: the generated results (the report, the studies, the benchmarks) as pages.

The report (results/REPORT.md) and the benchmarks (results/benchmarks/*.md) are written by
`vivsim report`, `make bench` and the validation scripts; the site shows them as they are,
never retyped. Each page below is added to the site from its file under results/, and the
figures and tables it links to beside it, so that its relative links (`fig2_sweep.png`,
`table2_sweep.csv`) resolve. Nothing is written into results/: mkdocs reads each file where
it lies and copies it into the site. A page whose file does not exist (a checkout where it
was never generated) becomes a short page that names the command that writes it.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "results"

#: page in the site <- file under results/, and the command that writes it
PAGES = {
    "validation/report.md": ("REPORT.md", "vivsim report"),
    "validation/comparison.md": ("validation/COMPARISON.md", "make compare"),
    "validation/robustness.md": ("robustness/ROBUSTNESS.md", "make robustness"),
    "validation/control-map.md": ("control_map/CONTROL_MAP.md", "make control-map"),
    "validation/rejection.md": ("control_map/REJECTION.md", "make control-map"),
    "validation/robustness-wide.md": ("robustness/wide/wake-oscillator/ROBUSTNESS.md",
                                      "make robustness-wide"),
    "validation/robustness-wide-ns.md": ("robustness/wide/navier-stokes/ROBUSTNESS.md",
                                         "make robustness-wide"),
    "validation/cfl-study.md": ("validation/CFL_STUDY.md", "python validation/cfl_study.py"),
    "validation/forced-openfoam.md": ("validation/FORCED_OPENFOAM.md",
                                      "python validation/openfoam/forced_compare.py"),
    "validation/one-dof.md": ("validation/ONE_DOF.md", "python validation/openfoam/one_dof.py"),
    "validation/navier-stokes.md": ("validation/NS_RESULTS.md",
                                    "python benchmarks/bench_navier_stokes.py"),
    "performance/results.md": ("benchmarks/RESULTS.md", "make bench"),
    "performance/threads.md": ("benchmarks/THREADS.md", "make bench"),
    "performance/fair.md": ("benchmarks/FAIR.md", "make bench"),
    "performance/environment.md": ("benchmarks/ENV.md", "make bench"),
}
#: files the pages link to: (glob under results/, folder in the site)
BESIDE = (
    ("*.png", "validation"),
    ("*.csv", "validation"),
    ("robustness/*.png", "validation"),
    ("robustness/wide/*/*.png", "validation"),
    ("robustness/*.csv", "validation"),
    ("control_map/*.png", "validation"),
    ("control_map/*.csv", "validation"),
    ("validation/*.csv", "validation"),
    ("benchmarks/*.csv", "performance"),
)
LINK = re.compile(r"(\]\()([^)\s#]+)")


def _add(files: Files, config, uri: str, *, path: Path | None = None, text: str = "") -> None:
    old = files.get_file_from_path(uri)
    if old is not None:
        files.remove(old)
    if path is not None:
        files.append(File.generated(config, uri, abs_src_path=str(path)))
    else:
        files.append(File.generated(config, uri, content=text))


def on_files(files: Files, config) -> Files:
    for uri, (source, command) in PAGES.items():
        path = RESULTS / source
        if path.is_file():
            _add(files, config, uri, path=path)
        else:
            title = Path(source).stem.replace("_", " ").capitalize()
            _add(files, config, uri, text=f"# {title}\n\nNot generated in this checkout: "
                                          f"`{command}` writes `results/{source}`.\n")
    for pattern, folder in BESIDE:
        for path in sorted(RESULTS.glob(pattern)):
            if path.is_file():
                _add(files, config, f"{folder}/{path.name}", path=path)
    return files


def on_page_markdown(markdown: str, page, config, files) -> str:
    """In a generated page, a link to another generated page's file under results/ (e.g.
    `THREADS.md` in RESULTS.md) points to that page in the site."""
    uri = page.file.src_uri
    if uri not in PAGES:
        return markdown
    here = posixpath.dirname(PAGES[uri][0])
    sources = {src: dest for dest, (src, _) in PAGES.items()}

    def relink(match: re.Match) -> str:
        target = posixpath.normpath(posixpath.join(here, match.group(2)))
        if target not in sources:
            return match.group(0)
        return match.group(1) + posixpath.relpath(sources[target], posixpath.dirname(uri))

    return LINK.sub(relink, markdown)


def on_serve(server, config, builder):
    """`mkdocs serve` rebuilds when a result is regenerated."""
    for folder in ("", "validation", "robustness", "benchmarks"):
        if (RESULTS / folder).is_dir():
            server.watch(str(RESULTS / folder), recursive=False)
    return server

"""Compile vivsim's kernels into numba's cache once, at install (make's install step):
the Navier-Stokes solver's, then the wake model's, the controllers' and the uncertainty's
through a short run of every packaged wake scenario (in a temporary folder). Later runs
and the tests load them from the cache instead of compiling them in each process; so do
the serial copies of the step's kernels that tests/fluid/test_threads.py compares with."""

import sys
import tempfile
from pathlib import Path

import vivsim
from vivsim.fluid.navier_stokes import warm_up
from vivsim.scenario.packaged import names

warm_up()
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "fluid"))
from serial_kernels import compile_all  # noqa: E402 - the tests' helper, beside them

compile_all()
with tempfile.TemporaryDirectory() as tmp:
    for name in (n for n in names() if n.startswith("wake/")):
        vivsim.run(name, Path(tmp) / f"{name.replace('/', '-')}.h5", time__end=110)
    # the rest of what the report runs (prescribed motion, 1-DOF, the classical laws):
    # its quick version on the wake model, figures included
    from vivsim.report.build import build_report

    build_report(Path(tmp) / "report", quick=True, jobs=1, models="wake", urs=[4.0, 5.0])

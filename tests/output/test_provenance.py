"""The cache key of a result (solver_revision) is derived from the code, not listed: it
covers every module a run imports and every data file of the package."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import vivsim
from vivsim.output.provenance import result_sources, solver_revision

pytestmark = pytest.mark.reliability

PACKAGE = Path(vivsim.__file__).parent

RUN = """
import json, sys
from vivsim.scenario import load_text
from vivsim.simulation import runner
from vivsim.simulation.loop import Simulation

for model in ("wake-oscillator", "navier-stokes"):
    text = f'''
name: probe
flow: {{reynolds: 100}}
fluid: {{model: {model}, grid: {{n_theta: 32, n_r: 16, r_outer: 10}}}}
structure: {{dof: [y], mass_ratio: 2.0, reduced_velocity: 5.0}}
controller: {{kind: nn-composite, start: 0.1}}
uncertainty: {{start: 0.2}}
time: {{end: 0.5, sample_every: 0.1}}
'''
    runner.run(load_text(text), out=sys.argv[1] + f"/{model}.h5")
print(json.dumps(sorted(m for m in sys.modules if m == "vivsim" or m.startswith("vivsim."))))
"""


def _copy(tmp_path: Path) -> Path:
    copy = tmp_path / "vivsim"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def test_a_changed_reference_value_changes_the_key(tmp_path):
    copy = _copy(tmp_path)
    assert solver_revision(copy) == solver_revision()
    reference = copy / "data" / "reference.yaml"
    text = reference.read_text()
    assert "coefficients: [-3.3265, 0.1816, 1.6e-4]" in text  # Williamson's St fit
    reference.write_text(text.replace("[-3.3265, 0.1816, 1.6e-4]", "[-3.3265, 0.1817, 1.6e-4]"))
    assert solver_revision(copy) != solver_revision()


def test_code_changes_the_key_and_comments_do_not(tmp_path):
    copy = _copy(tmp_path)
    kernel = copy / "body" / "rk4.py"
    kernel.write_text(kernel.read_text() + "\n# a comment\n")
    same = solver_revision(copy)
    kernel.write_text(kernel.read_text().replace("h / 6 * (a1", "h / 6.0 * (a1", 1))
    assert same == solver_revision() != solver_revision(copy)


def test_every_module_a_run_loads_is_in_the_key(tmp_path):
    """A run of each fluid model with a controller and an uncertainty, written to a file:
    every vivsim module it imported must be one the key hashes."""
    env = {**os.environ, "PYTHONPATH": str(PACKAGE.parent)}
    done = subprocess.run([sys.executable, "-c", RUN, str(tmp_path)], env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    loaded = set(json.loads(done.stdout.splitlines()[-1]))
    hashed = set()
    for path in result_sources():
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        hashed.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    assert loaded - hashed == set()
    assert "vivsim.fluid.navier_stokes.step" in loaded  # the probe did run the CFD kernels


def test_a_stored_revision_is_found_by_every_byte_and_never_stale(tmp_path, monkeypatch):
    """The process-wide revision is stored by the hash of every byte of the package: the
    same bytes find it without parsing; one changed byte (a comment) or an unreadable
    store is parsed again, not trusted."""
    from vivsim.output import provenance

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    copy = _copy(tmp_path)
    stored = provenance._stored_revision(copy)
    assert provenance._revisions_file().is_file()

    def parsed(base):
        raise AssertionError("parsed again")

    monkeypatch.setattr(provenance, "_revision", parsed)
    assert provenance._stored_revision(copy) == stored  # found, not parsed
    provenance._revisions_file().write_text("[not, a, mapping")
    with pytest.raises(AssertionError, match="parsed again"):
        provenance._stored_revision(copy)
    kernel = copy / "body" / "rk4.py"
    kernel.write_text(kernel.read_text() + "\n# a comment\n")
    with pytest.raises(AssertionError, match="parsed again"):
        provenance._stored_revision(copy)
    monkeypatch.undo()
    assert stored == solver_revision(copy)  # what was stored is the parsed revision

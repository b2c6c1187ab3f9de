"""`pip install .` into a clean virtual environment, then `vivsim init` and `vivsim run`
outside the repository: the packaged scenarios and the entry point work without a checkout."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest
from conftest import ROOT


def _sh(*args, **kwargs):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=300,
                          **kwargs)  # fmt: skip


@pytest.mark.slow
def test_pip_install_then_init_and_run_outside_the_repository(tmp_path):
    venv = tmp_path / "venv"
    made = _sh(sys.executable, "-m", "venv", "--without-pip", venv)
    if made.returncode != 0:
        pytest.skip(f"cannot create a virtual environment: {made.stderr.strip()[:200]}")
    py = venv / "bin" / "python"
    # the dependencies (and pip, setuptools) from this test environment, without its vivsim:
    # a path in a .pth file is added to sys.path, but its own .pth files (the editable
    # install's finder) are not read
    site = Path(_sh(py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])")
                .stdout.strip())  # fmt: skip
    (site / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    src = tmp_path / "src"  # a copy: an in-tree build leaves nothing in the checkout
    shutil.copytree(ROOT / "vivsim", src / "vivsim",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    build = _sh(py, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                "--no-index", src, cwd=tmp_path)  # fmt: skip
    if build.returncode != 0 and ("No module named pip" in build.stderr
                                  or "invalid command 'bdist_wheel'" in build.stderr):
        pytest.skip("no pip or no wheel-building setuptools (>= 77) in the test environment")
    assert build.returncode == 0, build.stderr[-2000:]
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")
    # the kernels as Python: a cold compile of the installed copy would be most of this
    # test's time, and the compiled kernels are every other test's subject
    env["NUMBA_DISABLE_JIT"] = "1"
    where = _sh(py, "-c", "import vivsim; print(vivsim.__file__)", cwd=work, env=env)
    assert str(venv) in where.stdout and str(ROOT) not in where.stdout, where.stdout
    vivsim = venv / "bin" / "vivsim"
    init = _sh(vivsim, "init", "demo", ".", cwd=work, env=env)
    assert init.returncode == 0 and (work / "demo.yaml").exists(), init.stderr
    run = _sh(vivsim, "run", "demo.yaml", "--set", "time.end=110", "--json", cwd=work, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert (work / "results" / "demo.h5").exists() and '"suppression_percent"' in run.stdout
    listing = _sh(vivsim, "scenarios", cwd=work, env=env)
    assert "ns-demo" in listing.stdout and "validation-sweep-base" in listing.stdout

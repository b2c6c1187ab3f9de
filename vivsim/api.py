"""The Python API: `vivsim.run` and `vivsim.load`.

    import vivsim
    res = vivsim.run("demo", time__end=150, out="results/demo.h5")   # -> a Result
    res.summary["y_max"], res["y"]                                   # summary, time series
    tree = vivsim.load(res.path)                                     # -> xarray.DataTree
    tree["timeseries"].ds["y"].plot()

`run` takes a scenario path, a packaged scenario's name, a LoadedScenario or a plain dict
(the YAML's structure); keyword overrides use `__` for the dots of the scenario keys
(`structure__mass_ratio=2.56`), or give them as `overrides={"structure.mass_ratio": 2.56}`.
`load` needs the `xarray` extra (`pip install "vivsim[xarray]"`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def _scenario(scenario):
    from vivsim.scenario import LoadedScenario, load, load_text
    from vivsim.scenario.packaged import resolve

    if isinstance(scenario, LoadedScenario):
        return scenario
    if isinstance(scenario, dict):
        import yaml

        return load_text(yaml.safe_dump(scenario, sort_keys=False))
    return load(resolve(scenario))


def run(scenario, out: str | Path | None = None, *, overrides: dict | None = None,
        force: bool = True, resume: bool = False, progress: bool = False, **keys: Any):
    """Run a scenario to its HDF5 file and return the file as a `vivsim.output.result_file.Result`.

    out: the .h5 file or a directory (default results/NAME.h5); force (default True in
    Python): replace an existing file; resume: continue from its checkpoint; progress:
    show the progress bar (or plain lines off a terminal). Errors raise
    vivsim.common.errors.ScenarioError (bad scenario) or another VivsimError (a failed run)."""
    from vivsim.output.result_file import Result
    from vivsim.scenario import with_overrides
    from vivsim.simulation import runner
    from vivsim.simulation.progress import run_progress

    changes = dict(overrides or {})
    changes.update({k.replace("__", "."): v for k, v in keys.items()})
    loaded = with_overrides(_scenario(scenario), changes)
    with run_progress(f"run {loaded.scenario.name}", loaded.scenario.time.end,
                      quiet=not progress) as bar:  # fmt: skip
        path, _, _ = runner.run(loaded, out=out, resume=resume, force=force, progress=bar)
    return Result(path)


def load(path: str | Path):
    """A result file as an `xarray.DataTree` (every group, named dimensions, units in the
    attributes): tree["timeseries"], tree["controller"], tree["fields"], tree["grid"],
    tree["summary"].attrs, tree.attrs (scenario, provenance)."""
    try:
        import xarray as xr
    except ImportError:
        raise ImportError(
            'vivsim.load needs xarray and h5netcdf: pip install "vivsim[xarray]"'
        ) from None
    if not hasattr(xr, "open_datatree"):
        raise ImportError(
            f"vivsim.load needs xarray >= 2024.10 (DataTree); found {xr.__version__}: "
            'pip install -U "vivsim[xarray]"'
        )
    try:
        import h5netcdf  # noqa: F401
    except ImportError:
        raise ImportError('vivsim.load needs h5netcdf: pip install "vivsim[xarray]"') from None
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"result file '{path}' does not exist")
    return xr.open_datatree(path, engine="h5netcdf", phony_dims="access")

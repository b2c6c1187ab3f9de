"""The Python API (vivsim.run, vivsim.load) and the result file's schema: dimension scales
on every dataset, safe summary names with units, provenance, no all-zero series."""

from __future__ import annotations

import warnings

import h5py
import numpy as np
import pytest
from conftest import WAKE_FREE

import vivsim
from vivsim.common.errors import ScenarioError
from vivsim.output.result_file import Result
from vivsim.scenario import load_text

#: its module fixture is built once: every test of the module runs on one worker
pytestmark = pytest.mark.xdist_group("test_api")

TINY_NS = """\
name: tiny-ns
flow: {reynolds: 100}
fluid: {model: navier-stokes, grid: {n_theta: 32, n_r: 16, r_outer: 10}}
structure: {dof: [x, y], mass_ratio: 2.0, reduced_velocity: 5.0}
controller: {kind: nn-simple, start: 1.0}
time: {end: 2.0, sample_every: 0.1}
output: {fields_every: 1.0, checkpoint_every: 0}
"""


@pytest.fixture(scope="module")
def ns_result(tmp_path_factory):
    return vivsim.run(load_text(TINY_NS), tmp_path_factory.mktemp("api") / "tiny.h5")


def test_run_takes_a_packaged_name_and_overrides(tmp_path):
    res = vivsim.run("demo", tmp_path, time__end=110.0, overrides={"controller.start": 100.0})
    assert isinstance(res, Result) and res.path == tmp_path / "demo.h5"
    assert res["t"][-1] == pytest.approx(110.0) and res.summary["y_max"] > 0.1
    assert res.summary["f_y_over_f_n"] == res.summary["f_y/f_n"]
    with pytest.raises(ScenarioError, match="did you mean"):
        vivsim.run("demo", tmp_path, time__ends=3.0)


def test_run_takes_numpy_scalars_as_overrides(tmp_path):
    """Issue 29 item 11: numpy scalars (np.float64, a loop over np.arange) are numbers; a
    value a scenario cannot hold is vivsim's error, not yaml's."""
    wake = load_text(WAKE_FREE)
    for end in np.arange(2.0, 4.0, 1.0):
        res = vivsim.run(wake, tmp_path / f"e{end:g}.h5", time__end=end,
                         overrides={"structure.mass": np.float32(1.571), "output.fields_every":
                                    np.int64(0), "structure.dof": np.array(["y"])})  # fmt: skip
        assert res["t"][-1] == pytest.approx(float(end))
    with pytest.raises(ScenarioError, match="time.end"):
        vivsim.run(wake, tmp_path, time__end=object())


def test_load_opens_every_group_without_warnings(ns_result):
    import xarray  # noqa: F401 - a dev dependency (make test installs it): fail, never skip
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tree = vivsim.load(ns_result.path)
        groups = {node.path: node.to_dataset().load() for node in tree.subtree}
    assert set(groups) >= {"/", "/timeseries", "/controller", "/fields", "/grid", "/summary"}
    for path, ds in groups.items():
        assert not any(str(d).startswith("phony_dim") for d in ds.dims), (path, ds.dims)
    assert groups["/controller"]["w_hat"].dims == ("t", "neuron")
    assert groups["/fields"]["vorticity"].dims == ("t", "theta", "r")
    assert groups["/timeseries"]["y"].attrs["units"] == "m"
    summary = tree["summary"].attrs
    assert "f_y_over_f_n" in summary and "units" in summary
    assert all("/" not in k for k in summary if k != "f_y/f_n")  # the old name, deprecated


def test_file_has_units_provenance_and_no_duplicates(ns_result):
    with h5py.File(ns_result.path) as h5:
        attrs = dict(h5.attrs)
        assert attrs["finished"].endswith("+00:00") and attrs["created"].endswith("+00:00")
        for key in ("git_revision", "numpy_version", "numba_version", "python_version",
                    "h5py_version", "command_line", "vivsim_version"):  # fmt: skip
            assert key in attrs, key
        assert attrs["numpy_version"] == np.__version__
        assert "fluid_fluid_model" not in attrs and attrs["fluid_model"] == "navier-stokes"
    assert ns_result.summary_units["y_max"] == "m"
    assert ns_result.summary_units["suppression_percent"] == "%"


def test_free_run_stores_no_zero_controller_series(tmp_path):
    res = vivsim.run(load_text(WAKE_FREE.replace("end: 40.0", "end: 5.0")), tmp_path / "f.h5")
    with h5py.File(res.path) as h5:
        stored = set(h5["timeseries"])
        assert not stored & {"u", "delta", "delta_hat", "controllability_det"}
        assert "controller" not in h5
    for name in ("u", "delta", "delta_hat", "controllability_det"):  # the reader gives zeros
        assert np.all(res[name] == 0) and len(res[name]) == len(res["t"])


def test_reader_keeps_reading_old_summary_names(tmp_path):
    res = vivsim.run(load_text(WAKE_FREE.replace("end: 40.0", "end: 5.0")), tmp_path / "o.h5")
    with h5py.File(res.path, "a") as h5:  # as files before the safe names were written
        s = h5["summary"].attrs
        for key in ("f_y_over_f_n", "units", "long_names"):
            del s[key]
        del h5.attrs["omitted_series"]
    old = Result(res.path)
    assert old.summary["f_y_over_f_n"] == old.summary["f_y/f_n"] and old.summary_units == {}


def test_load_names_the_extra_when_xarray_is_missing(monkeypatch, ns_result):
    import builtins

    real = builtins.__import__

    def no_xarray(name, *args, **kwargs):
        if name == "xarray":
            raise ImportError("no xarray")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_xarray)
    with pytest.raises(ImportError, match=r"vivsim\[xarray\]"):
        vivsim.load(ns_result.path)

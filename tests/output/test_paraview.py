"""`vivsim export`: the field snapshots as XDMF and VTK that meshio (ParaView's formats)
reads back with the polar grid's points and cells and the result's own field values."""

from __future__ import annotations

import h5py
import meshio
import numpy as np
import pytest

import vivsim
from vivsim.cli import app
from vivsim.output.result_file import Result
from vivsim.scenario import load_text

#: its module fixture is built once: every test of the module runs on one worker
pytestmark = pytest.mark.xdist_group("test_paraview")

TINY = """\
name: tiny-fields
flow: {reynolds: 100}
fluid: {model: navier-stokes, grid: {n_theta: 32, n_r: 16, r_outer: 8}}
structure: {dof: [x, y], mass_ratio: 2.0, reduced_velocity: 5.0}
time: {end: 1.5, sample_every: 0.1}
output: {fields_every: 0.5, checkpoint_every: 0}
"""


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    return vivsim.run(load_text(TINY), tmp_path_factory.mktemp("fields") / "tiny.h5").path


def _stored(path):
    with h5py.File(path) as h5:
        return (h5["grid/r"][:], h5["grid/theta"][:], h5["fields/t"][:],
                h5["fields/vorticity"][:], h5["fields/pressure"][:])  # fmt: skip


def test_xdmf_series_has_the_grid_and_the_fields_of_the_result(result, runner, tmp_path):
    out = tmp_path / "tiny.xdmf"
    res = runner.invoke(app, ["export", str(result), "--out", str(out)])
    assert res.exit_code == 0, res.output
    r, theta, times, vorticity, pressure = _stored(result)
    with meshio.xdmf.TimeSeriesReader(str(out)) as reader:
        points, cells = reader.read_points_cells()
        assert len(points) == len(theta) * len(r)
        assert cells[0].type == "quad" and len(cells[0].data) == len(theta) * (len(r) - 1)
        # point k = (theta index i, r index j), theta-major as the fields are stored
        i, j = 5, 7
        assert np.allclose(points[i * len(r) + j, :2],
                           [r[j] * np.cos(theta[i]), r[j] * np.sin(theta[i])])  # fmt: skip
        assert reader.num_steps == len(times) >= 3
        for k in range(reader.num_steps):
            t, data, _ = reader.read_data(k)
            assert t == pytest.approx(times[k])
            assert np.array_equal(data["vorticity"], vorticity[k].ravel())
            assert np.array_equal(data["pressure"], pressure[k].ravel())


def test_quads_close_around_the_cylinder_and_cover_the_annulus(result, runner, tmp_path):
    out = tmp_path / "tiny.xdmf"
    assert runner.invoke(app, ["export", str(result), "--out", str(out)]).exit_code == 0
    with meshio.xdmf.TimeSeriesReader(str(out)) as reader:
        points, cells = reader.read_points_cells()
    quads = points[cells[0].data][:, :, :2]  # (cell, corner, xy)
    x, y = quads[..., 0], quads[..., 1]
    # shoelace: every quad counter-clockwise with a positive area, the areas summing to the
    # annulus between the first and last radius less the polygon's chord error
    area = 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)
    r, theta, *_ = _stored(result)
    n = len(theta)
    polygon = 0.5 * n * np.sin(2 * np.pi / n) * (r[-1] ** 2 - r[0] ** 2)
    assert np.all(area > 0) and np.sum(area) == pytest.approx(polygon, rel=1e-9)


def test_vtk_in_the_lab_frame_moves_each_snapshot_with_the_body(result, runner, tmp_path):
    out = tmp_path / "lab.pvd"
    res = runner.invoke(app, ["export", str(result), "--format", "vtk", "--frame", "lab",
                              "--out", str(out)])  # fmt: skip
    assert res.exit_code == 0, res.output
    r, theta, times, vorticity, _ = _stored(result)
    files = sorted((tmp_path / "lab").glob("*.vtu"))
    assert len(files) == len(times) and out.read_text().count("<DataSet") == len(times)
    series = Result(result)
    for k, f in enumerate(files):
        mesh = meshio.read(f)
        body = [np.interp(times[k], series["t"], series[c]) for c in ("x", "y")]
        assert mesh.field_data["x"][0] == pytest.approx(body[0])
        assert mesh.field_data["y"][0] == pytest.approx(body[1])
        assert np.allclose(mesh.points[0, :2], [r[0] * np.cos(theta[0]) + body[0],
                                                r[0] * np.sin(theta[0]) + body[1]])  # fmt: skip
        assert np.array_equal(mesh.point_data["vorticity"], vorticity[k].ravel())


def test_export_refuses_to_overwrite_and_to_replace_the_result(result, runner, tmp_path):
    out = tmp_path / "tiny.xdmf"
    assert runner.invoke(app, ["export", str(result), "--out", str(out)]).exit_code == 0
    again = runner.invoke(app, ["export", str(result), "--out", str(out)])
    assert again.exit_code == 2 and "--force" in again.output
    assert runner.invoke(app, ["export", str(result), "--out", str(out), "--force"]).exit_code == 0
    beside = result.with_suffix(".xdmf")  # its heavy data would be the result file itself
    res = runner.invoke(app, ["export", str(result), "--out", str(beside), "--force"])
    assert res.exit_code == 2 and "the result itself" in res.output
    assert Result(result).has_fields
    assert not list(tmp_path.glob(".*"))  # no staging folder left behind


def test_a_result_without_fields_is_one_line(runner, tmp_path, write_scenario):
    from conftest import WAKE_FREE

    path = tmp_path / "wake.h5"
    text = WAKE_FREE.replace("end: 40.0", "end: 2.0")
    assert runner.invoke(app, ["run", str(write_scenario(text)), "--out", str(path),
                               "-q"]).exit_code == 0  # fmt: skip
    res = runner.invoke(app, ["export", str(path)])
    assert res.exit_code == 2 and "no field snapshots" in res.output
    assert not list(tmp_path.glob("wake.fields*"))

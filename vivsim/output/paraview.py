"""A result's field snapshots for ParaView (or any XDMF / VTK reader), through meshio.

    export_fields(path, out=None, kind="xdmf", frame="body", force=False) -> list[Path]

The polar grid is written as a structured curvilinear mesh: its points are the grid's
sample points (r_j cos theta_i, r_j sin theta_i), its cells the quads between neighbouring
points, closed around the cylinder (theta is periodic). Pressure and vorticity are point
data. The VTK files also carry the body's position (x, y) and velocity (vx, vy) at the
snapshot as field data (meshio's XDMF series has no field data; the result's /timeseries
has them at every sample).

The result stores its fields in the body-fixed frame (the grid moves with the body), and so
does `frame="body"`. `frame="lab"` places each snapshot's grid at the body's position, which
needs one mesh per snapshot: VTK only (an XDMF time series shares one mesh). The result
file holds vorticity and pressure, not the velocity, so no velocity is exported.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from vivsim.common.errors import ScenarioError
from vivsim.common.paths import check_parents
from vivsim.output.result_file import Result

KINDS = ("xdmf", "vtk")
FRAMES = ("body", "lab")
FIELDS = ("vorticity", "pressure")
BODY = ("x", "y", "vx", "vy")


def polar_mesh(r: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points (n_theta * n_r, 3), theta-major as the fields are stored, and the quads
    (n_theta * (n_r - 1), 4) between them, counter-clockwise, closed in theta."""
    rr, tt = np.meshgrid(r, theta)  # (n_theta, n_r)
    points = np.stack([rr * np.cos(tt), rr * np.sin(tt), np.zeros_like(rr)], axis=-1)
    n_theta, n_r = rr.shape
    i, j = np.meshgrid(np.arange(n_theta), np.arange(n_r - 1), indexing="ij")
    i_next = (i + 1) % n_theta

    def at(a, b):
        return (a * n_r + b).ravel()

    quads = np.stack([at(i, j), at(i, j + 1), at(i_next, j + 1), at(i_next, j)], axis=1)
    return points.reshape(-1, 3), quads


def default_output(path: Path, kind: str) -> Path:
    """Beside the result: NAME.fields.xdmf (with NAME.fields.h5), or NAME.fields.pvd
    (with the folder NAME.fields/ of one .vtu a snapshot)."""
    return path.with_name(path.stem + (".fields.xdmf" if kind == "xdmf" else ".fields.pvd"))


def check_export(kind: str, frame: str, out: Path, force: bool,
                 result: Path | None = None) -> list[Path]:  # fmt: skip
    """One line and exit 2 for a bad option or an output in the way; returns the paths the
    export writes."""
    if kind not in KINDS:
        raise ScenarioError(f"--format: '{kind}' is not one of {', '.join(KINDS)}")
    if frame not in FRAMES:
        raise ScenarioError(f"--frame: '{frame}' is not one of {', '.join(FRAMES)}")
    if frame == "lab" and kind == "xdmf":
        raise ScenarioError("--frame lab needs --format vtk (an XDMF series shares one mesh)")
    wanted = {"xdmf": ".xdmf", "vtk": ".pvd"}[kind]
    if out.suffix != wanted:
        raise ScenarioError(f"--out: '{out}' must end in {wanted} for --format {kind}")
    paths = [out, out.with_suffix(".h5") if kind == "xdmf" else out.with_suffix("")]
    check_parents(out, "--out")
    for p in paths:
        if result is not None and p.absolute() == Path(result).absolute():
            raise ScenarioError(f"--out: '{out}' would write '{p}', the result itself")
        if p.exists() and not force:
            raise ScenarioError(f"--out: '{p}' exists; --force replaces it")
    return paths


def _snapshots(res: Result, frame: str):
    """(time, point data, field data, offset of the grid) of each snapshot."""
    t = res["t"]
    for k, time in enumerate(res.field_times):
        body = {name: np.array([np.interp(time, t, res[name])]) for name in BODY}
        data = {name: np.asarray(res.field(name, k), dtype=float).ravel() for name in FIELDS}
        offset = np.array([body["x"][0], body["y"][0], 0.0]) if frame == "lab" else np.zeros(3)
        yield float(time), data, body, offset


def export_fields(path: Path, out: Path | None = None, kind: str = "xdmf",
                  frame: str = "body", force: bool = False) -> list[Path]:  # fmt: skip
    """Write the snapshots of the result at `path`; returns the files written. Everything is
    written into a temporary folder beside the output first and then moved into place."""
    path = Path(path)
    out = (Path(out) if out is not None else default_output(path, kind)).absolute()
    targets = check_export(kind, frame, out, force, path)
    res = Result(path)
    if not res.has_fields or res.grid is None or len(res.field_times) == 0:
        raise ScenarioError(f"'{path}' has no field snapshots (set output.fields_every > 0)")
    points, quads = polar_mesh(res.grid["r"], res.grid["theta"])
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent, prefix=f".{out.name}.") as tmp:
        staged = Path(tmp) / out.name
        writer = _write_xdmf if kind == "xdmf" else _write_vtk
        writer(staged, points, quads, _snapshots(res, frame))
        for final in reversed(targets):  # the data first, then the file that names it
            source = Path(tmp) / final.name
            if final.is_dir():
                shutil.rmtree(final)
            os.replace(source, final)
    return targets


def _write_xdmf(out: Path, points, quads, snapshots) -> None:
    import h5py
    import meshio

    class Writer(meshio.xdmf.TimeSeriesWriter):
        """meshio 5.3 opens the heavy-data file in the working directory, not beside the
        .xdmf; this one opens it beside (the .xdmf names it by its base name either way)."""

        def __enter__(self):
            self.h5_filename = str(self.filename.with_suffix(".h5"))
            self.h5_file = h5py.File(self.h5_filename, "w")
            return self

    with Writer(out) as writer:
        writer.write_points_cells(points, [("quad", quads)])
        for time, data, _, _ in snapshots:
            writer.write_data(time, point_data=data)


def _add_field_data(vtu: Path, values: dict[str, np.ndarray]) -> None:
    """meshio's .vtu writer drops field data: add it as the grid's <FieldData> (one tuple
    an array, ASCII, which VTK's XML readers accept beside binary point data)."""
    arrays = "".join(f'<DataArray type="Float64" Name={quoteattr(k)} NumberOfTuples="1" '
                     f'format="ascii">{float(v[0])!r}</DataArray>'
                     for k, v in values.items())  # fmt: skip
    text = vtu.read_text()
    tag = "<UnstructuredGrid>"
    if tag not in text:
        raise RuntimeError(f"unexpected .vtu layout of meshio in {vtu}")
    vtu.write_text(text.replace(tag, f"{tag}\n<FieldData>{arrays}</FieldData>", 1))


def _write_vtk(out: Path, points, quads, snapshots) -> None:
    import meshio

    folder = out.with_suffix("")
    folder.mkdir()
    entries = []
    for k, (time, data, body, offset) in enumerate(snapshots):
        name = f"{folder.name}_{k:04d}.vtu"
        meshio.write(folder / name, meshio.Mesh(points + offset, [("quad", quads)],
                                                point_data=data))  # fmt: skip
        _add_field_data(folder / name, body)
        file = quoteattr(f"{folder.name}/{name}")
        entries.append(f'    <DataSet timestep="{time:.10g}" file={file}/>')
    collection = "\n".join(entries)
    out.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                   f"  <Collection>\n{collection}\n  </Collection>\n</VTKFile>\n")

"""HDF5 output (SPEC section 4), its one reader, checkpoints and output locks.

A run writes `NAME.partial.h5` and renames it to `NAME.h5` only when complete, so a
crash or kill never leaves a half-written file under the final name. Time series are
streamed in chunks (memory stays flat); `t` is an HDF5 dimension scale, so
`xarray.open_dataset(path, group="timeseries", engine="h5netcdf")` opens the group.
Checkpoints (`NAME.checkpoint.npz`) are written to a temporary name and renamed.
"""

from __future__ import annotations

import datetime as _dt
import errno
import os
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .errors import OutputError

#: name -> (units, long name) of every time-series dataset
TIMESERIES = {
    "t": ("s", "time"),
    "x": ("m", "in-line displacement"),
    "y": ("m", "cross-flow displacement"),
    "vx": ("m/s", "in-line velocity"),
    "vy": ("m/s", "cross-flow velocity"),
    "ax": ("m/s^2", "in-line acceleration"),
    "ay": ("m/s^2", "cross-flow acceleration"),
    "fx": ("N/m", "drag force per unit span"),
    "fy": ("N/m", "lift force per unit span"),
    "cd": ("1", "drag coefficient fx / (rho U^2 D / 2)"),
    "cl": ("1", "lift coefficient fy / (rho U^2 D / 2)"),
    "u": ("N/m", "control force f_C"),
    "delta": ("m/s^2", "plant uncertainty Delta"),
    "delta_hat": ("m/s^2", "controller's estimate of Delta"),
    "controllability_det": ("1/kg^2", "det M = -(b + Delta2)^2"),
}
CHUNK = 512


def partial_path(final: Path) -> Path:
    return final.with_name(final.stem + ".partial.h5")


def checkpoint_path(final: Path) -> Path:
    return final.with_name(final.stem + ".checkpoint.npz")


def lock_path(final: Path) -> Path:
    return final.with_name(final.stem + ".lock")


class OutputLock:
    """An exclusive lock file per output (O_EXCL); a stale lock of a dead process is taken over."""

    def __init__(self, final: Path):
        self.path = lock_path(final)
        self.held = False

    def acquire(self) -> None:
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                if _lock_is_stale(self.path):
                    self.path.unlink(missing_ok=True)
                    continue
                raise OutputError(
                    f"{self.path.with_suffix('.h5').name} is being written by another run "
                    f"(lock {self.path}); wait for it or remove the lock if that run is gone"
                ) from None
            except OSError as exc:
                raise OutputError(f"cannot write in {self.path.parent}: {exc.strerror}") from None
            with os.fdopen(fd, "w") as f:
                f.write(str(os.getpid()))
            self.held = True
            return

    def release(self) -> None:
        if self.held:
            self.path.unlink(missing_ok=True)
            self.held = False


def _lock_is_stale(path: Path) -> bool:
    try:
        pid = int(path.read_text().strip() or "0")
    except (OSError, ValueError):
        return False
    if pid <= 0:
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return False


def _os_error(exc: OSError, path: Path) -> OutputError:
    if exc.errno == errno.ENOSPC:
        return OutputError(f"disk full while writing {path}")
    return OutputError(f"cannot write {path}: {exc.strerror or exc}")


class ResultWriter:
    """Streams one run into NAME.partial.h5; `finalize` writes the summary and renames."""

    def __init__(self, final: Path, root_attrs: dict, neurons: int = 0, grid: dict | None = None):
        self.final = Path(final)
        self.partial = partial_path(self.final)
        self.neurons = neurons
        self._buffer: list[tuple] = []
        self._w_buffer: list[np.ndarray] = []
        self.n = 0
        self.n_fields = 0
        try:
            self.final.parent.mkdir(parents=True, exist_ok=True)
            self.h5 = h5py.File(self.partial, "w")
        except OSError as exc:
            raise _os_error(exc, self.partial) from None
        for k, v in root_attrs.items():
            self.h5.attrs[k] = v
        self.h5.attrs["vivsim_version"] = __version__
        self.h5.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat()
        g = self.h5.create_group("timeseries")
        for name, (units, long_name) in TIMESERIES.items():
            ds = g.create_dataset(name, (0,), maxshape=(None,), dtype="f8", chunks=(CHUNK,))
            ds.attrs["units"] = units
            ds.attrs["long_name"] = long_name
        g["t"].make_scale("t")
        for name in TIMESERIES:
            if name != "t":
                g[name].dims[0].attach_scale(g["t"])
        if neurons:
            c = self.h5.create_group("controller")
            ds = c.create_dataset(
                "w_hat", (0, neurons), maxshape=(None, neurons), dtype="f8", chunks=(CHUNK, neurons)
            )
            ds.attrs["units"] = "N/m per unit activation"
            ds.attrs["long_name"] = "RBF output weights W_hat"
        if grid is not None:
            gg = self.h5.create_group("grid")
            for name, values in grid.items():
                gg.create_dataset(name, data=values).attrs["units"] = "m" if name == "r" else "rad"

    def sample(self, row: dict, w_hat: np.ndarray | None = None) -> None:
        self._buffer.append(tuple(row[name] for name in TIMESERIES))
        if self.neurons:
            self._w_buffer.append(np.asarray(w_hat, dtype=float))
        if len(self._buffer) >= CHUNK:
            self.flush()

    def flush(self) -> None:
        if not self._buffer:
            return
        try:
            block = np.array(self._buffer, dtype=float)
            g = self.h5["timeseries"]
            m = self.n + len(block)
            for j, name in enumerate(TIMESERIES):
                g[name].resize((m,))
                g[name][self.n : m] = block[:, j]
            if self.neurons:
                w = self.h5["controller/w_hat"]
                w.resize((m, self.neurons))
                w[self.n : m] = np.array(self._w_buffer)
            self.n = m
            self._buffer.clear()
            self._w_buffer.clear()
            self.h5.flush()
        except OSError as exc:
            raise _os_error(exc, self.partial) from None

    def snapshot(self, t: float, fields: dict[str, np.ndarray]) -> None:
        if "fields" not in self.h5:
            g = self.h5.create_group("fields")
            g.create_dataset("t", (0,), maxshape=(None,), dtype="f8").attrs["units"] = "s"
            for name, units in (("vorticity", "1/s"), ("pressure", "Pa")):
                shape = fields[name].shape
                ds = g.create_dataset(
                    name,
                    (0, *shape),
                    maxshape=(None, *shape),
                    dtype="f4",
                    chunks=(1, *shape),
                    compression="gzip",
                    compression_opts=1,
                )
                ds.attrs["units"] = units
        g = self.h5["fields"]
        k = self.n_fields
        try:
            for name in ("t", "vorticity", "pressure"):
                g[name].resize((k + 1, *g[name].shape[1:]))
            g["t"][k] = t
            g["vorticity"][k] = fields["vorticity"]
            g["pressure"][k] = fields["pressure"]
            self.n_fields = k + 1
        except OSError as exc:
            raise _os_error(exc, self.partial) from None

    def close(self) -> None:
        try:
            self.flush()
        finally:
            if self.h5.id.valid:
                self.h5.close()

    def finalize(self, summary: dict, extra_attrs: dict | None = None) -> Path:
        self.flush()
        s = self.h5.require_group("summary")
        for k, v in summary.items():
            s.attrs[k] = v
        for k, v in (extra_attrs or {}).items():
            self.h5.attrs[k] = v
        self.h5.close()
        try:
            os.replace(self.partial, self.final)
        except OSError as exc:
            raise _os_error(exc, self.final) from None
        return self.final


def read_snapshots(path: Path, until: float) -> list[tuple[float, dict]]:
    """Snapshots with t <= until from a (possibly partial) file, for resume; [] if unreadable."""
    try:
        with h5py.File(path, "r") as h5:
            if "fields" not in h5:
                return []
            g = h5["fields"]
            return [
                (float(t), {"vorticity": g["vorticity"][k], "pressure": g["pressure"][k]})
                for k, t in enumerate(g["t"][:])
                if t <= until + 1e-9
            ]
    except (OSError, KeyError):
        return []


class Result:
    """The one reader of a result file, shared by plot, report and tests."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        with h5py.File(self.path, "r") as h5:
            self.attrs = dict(h5.attrs)
            self.timeseries = {k: h5["timeseries"][k][:] for k in h5["timeseries"]}
            self.summary = dict(h5["summary"].attrs) if "summary" in h5 else {}
            self.w_hat = h5["controller/w_hat"][:] if "controller/w_hat" in h5 else None
            self.has_fields = "fields" in h5
            self.grid = {k: h5["grid"][k][:] for k in h5["grid"]} if "grid" in h5 else None
            self.field_times = h5["fields/t"][:] if self.has_fields else np.array([])

    @property
    def scenario_text(self) -> str:
        return str(self.attrs.get("scenario", ""))

    def field(self, name: str, index: int) -> np.ndarray:
        with h5py.File(self.path, "r") as h5:
            return h5["fields"][name][index]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.timeseries[name]


def save_checkpoint(path: Path, arrays: dict[str, np.ndarray]) -> None:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise _os_error(exc, path) from None


def load_checkpoint(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}

"""HDF5 output (SPEC section 4), its one reader, checkpoints and output locks.

A run writes `NAME.h5.partial` and renames it to `NAME.h5` only when complete, so a
crash or kill never leaves a half-written file under the final name. Time series are
streamed in chunks (memory stays flat); `t` is an HDF5 dimension scale, so
`xarray.open_dataset(path, group="timeseries", engine="h5netcdf")` opens the group.
Checkpoints (`NAME.h5.checkpoint`) are written to a temporary name and renamed.

Every auxiliary file is the final path plus a suffix that does not end in `.h5` and is
no other suffix's ending (`.partial`, `.checkpoint`, `.checkpoint.tmpPID`, `.lock`), and
every final path ends in `.h5`; so no run's file can be another run's file, whatever
the names. Before each write the free space is checked (`ensure_space`): a full disk
stops the run with "no space left on device" while the file on disk is still the
consistent one of the last flush, never inside the HDF5 library, whose write errors
surface late (when a dataset is released) and can crash the process.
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


#: bytes kept free below every write, so that closing a file after a refused write succeeds
RESERVE_BYTES = 64 * 1024


def partial_path(final: Path) -> Path:
    return final.with_name(final.name + ".partial")


def checkpoint_path(final: Path) -> Path:
    return final.with_name(final.name + ".checkpoint")


def lock_path(final: Path) -> Path:
    return final.with_name(final.name + ".lock")


def output_directory(out: Path, needs: str) -> Path:
    """`out` created as a directory; ScenarioError if a file is in the way (`needs` says
    what needs the directory), OutputError if it cannot be created."""
    from .errors import ScenarioError

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ScenarioError(f"--out: '{out}' is a file, which is not allowed: {needs} a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create output directory {out}: {exc.strerror}") from None
    return out


def _human(n: float) -> str:
    return f"{n / 1e3:.0f} kB" if n < 1e6 else f"{n / 1e6:.1f} MB"


def ensure_space(path: Path, needed: float) -> None:
    """OutputError unless the file system of `path` has `needed` bytes plus a reserve free."""
    try:
        st = os.statvfs(path.parent)
    except (OSError, AttributeError):  # no statvfs (Windows) or no directory: let it try
        return
    free = st.f_bavail * st.f_frsize
    if free < needed + RESERVE_BYTES:
        raise OutputError(
            f"no space left on device for {path}: {_human(free)} free, about "
            f"{_human(needed + RESERVE_BYTES)} needed for the next write"
        )


class OutputLock:
    """An exclusive lock file per output (O_EXCL); a stale lock of a dead process is taken over."""

    def __init__(self, final: Path):
        self.final = Path(final)
        self.path = lock_path(self.final)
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
                    f"{self.final.name} is being written by another run "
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


def _os_error(exc: Exception, path: Path) -> OutputError:
    """One line for an OS or HDF5 write error (HDF5 reports ENOSPC inside RuntimeError)."""
    text = " ".join(str(exc).split())
    if getattr(exc, "errno", None) == errno.ENOSPC or "errno = 28" in text or (
        "No space left" in text
    ):
        return OutputError(f"no space left on device while writing {path}")
    why = getattr(exc, "strerror", None) or text[:120] or type(exc).__name__
    return OutputError(f"cannot write {path}: {why}")


class ResultWriter:
    """Streams one run into NAME.h5.partial; `finalize` writes the summary and renames.

    Datasets stay open for the writer's life (a released h5py dataset flushes its chunk
    cache where errors are only printed); after a failed write nothing more is written.
    """

    def __init__(self, final: Path, root_attrs: dict, neurons: int = 0, grid: dict | None = None):
        self.final = Path(final)
        self.partial = partial_path(self.final)
        self.neurons = neurons
        self._buffer: list[tuple] = []
        self._w_buffer: list[np.ndarray] = []
        self.n = 0
        self.n_fields = 0
        self.failed = False
        try:
            self.final.parent.mkdir(parents=True, exist_ok=True)
            ensure_space(self.partial, 0)
            self.h5 = h5py.File(self.partial, "w")
        except OSError as exc:
            raise _os_error(exc, self.partial) from None
        try:
            self._layout(root_attrs, grid)
        except (OSError, RuntimeError, ValueError) as exc:
            self.failed = True
            raise _os_error(exc, self.partial) from None

    def _layout(self, root_attrs: dict, grid: dict | None) -> None:
        for k, v in root_attrs.items():
            self.h5.attrs[k] = v
        self.h5.attrs["vivsim_version"] = __version__
        self.h5.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat()
        g = self.h5.create_group("timeseries")
        self._series = {}
        for name, (units, long_name) in TIMESERIES.items():
            ds = g.create_dataset(name, (0,), maxshape=(None,), dtype="f8", chunks=(CHUNK,))
            ds.attrs["units"] = units
            ds.attrs["long_name"] = long_name
            self._series[name] = ds
        self._series["t"].make_scale("t")
        for name, ds in self._series.items():
            if name != "t":
                ds.dims[0].attach_scale(self._series["t"])
        self._w = None
        if self.neurons:
            c = self.h5.create_group("controller")
            n = self.neurons
            self._w = c.create_dataset("w_hat", (0, n), maxshape=(None, n), dtype="f8",
                                       chunks=(CHUNK, n))  # fmt: skip
            self._w.attrs["units"] = "N/m per unit activation"
            self._w.attrs["long_name"] = "RBF output weights W_hat"
        if grid is not None:
            gg = self.h5.create_group("grid")
            for name, values in grid.items():
                gg.create_dataset(name, data=values).attrs["units"] = "m" if name == "r" else "rad"
        self._fields: dict[str, h5py.Dataset] = {}

    def _guarded(self, needed: float, write) -> None:
        """Run `write` after checking the space it needs; any failure ends the writing."""
        if self.failed:
            raise OutputError(f"{self.partial} is no longer written after an earlier error")
        try:
            ensure_space(self.partial, needed)
            write()
            self.h5.flush()
        except OutputError:
            self.failed = True
            raise
        except (OSError, RuntimeError) as exc:
            self.failed = True
            raise _os_error(exc, self.partial) from None

    def sample(self, row: dict, w_hat: np.ndarray | None = None) -> None:
        self._buffer.append(tuple(row[name] for name in TIMESERIES))
        if self.neurons:
            self._w_buffer.append(np.asarray(w_hat, dtype=float))
        if len(self._buffer) >= CHUNK:
            self.flush()

    def flush(self) -> None:
        if not self._buffer:
            return
        block = np.array(self._buffer, dtype=float)
        m = self.n + len(block)

        def write() -> None:
            for j, ds in enumerate(self._series.values()):
                ds.resize((m,))
                ds[self.n : m] = block[:, j]
            if self._w is not None:
                self._w.resize((m, self.neurons))
                self._w[self.n : m] = np.array(self._w_buffer)

        # whole chunks are allocated: at most one new chunk per dataset, plus metadata
        chunk_rows = max(len(block), CHUNK)
        self._guarded(16e3 + 8.0 * chunk_rows * (len(TIMESERIES) + self.neurons), write)
        self.n = m
        self._buffer.clear()
        self._w_buffer.clear()

    def _field_datasets(self, fields: dict[str, np.ndarray]) -> None:
        g = self.h5.create_group("fields")
        self._fields["t"] = g.create_dataset("t", (0,), maxshape=(None,), dtype="f8")
        self._fields["t"].attrs["units"] = "s"
        for name, units in (("vorticity", "1/s"), ("pressure", "Pa")):
            shape = fields[name].shape
            ds = g.create_dataset(
                name, (0, *shape), maxshape=(None, *shape), dtype="f4", chunks=(1, *shape),
                compression="gzip", compression_opts=1,
            )  # fmt: skip
            ds.attrs["units"] = units
            self._fields[name] = ds

    def snapshot(self, t: float, fields: dict[str, np.ndarray]) -> None:
        k = self.n_fields

        def write() -> None:
            if not self._fields:
                self._field_datasets(fields)
            for ds in self._fields.values():
                ds.resize((k + 1, *ds.shape[1:]))
            self._fields["t"][k] = t
            self._fields["vorticity"][k] = fields["vorticity"]
            self._fields["pressure"][k] = fields["pressure"]

        size = 4.0 * (fields["vorticity"].size + fields["pressure"].size)  # uncompressed
        self._guarded(16e3 + size, write)
        self.n_fields = k + 1

    def close(self) -> None:
        """Close the file; flush pending samples unless an earlier write failed."""
        try:
            if not self.failed:
                self.flush()
        finally:
            if self.h5.id.valid:
                try:
                    self.h5.close()
                except (OSError, RuntimeError):
                    pass  # already failed: the file on disk is that of the last flush

    def finalize(self, summary: dict, extra_attrs: dict | None = None) -> Path:
        self.flush()

        def write() -> None:
            s = self.h5.require_group("summary")
            for k, v in summary.items():
                s.attrs[k] = v
            for k, v in (extra_attrs or {}).items():
                self.h5.attrs[k] = v

        self._guarded(16e3, write)
        try:
            self.h5.close()
            os.replace(self.partial, self.final)
        except (OSError, RuntimeError) as exc:
            self.failed = True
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
    """Write to a temporary name, fsync, rename: the last checkpoint survives any failure."""
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    size = sum(np.asarray(a).nbytes for a in arrays.values())
    ensure_space(path, 4096.0 * (len(arrays) + 1) + size)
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

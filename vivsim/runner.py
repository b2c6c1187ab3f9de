"""Running one scenario to one HDF5 file: lock, writer, checkpoints, resume, progress.

Shared by `vivsim run`, `vivsim sweep` and `vivsim report`. Guarantees (README 'Reliability'):
- the final file appears only complete (written as NAME.partial.h5, then renamed);
- a checkpoint every `output.checkpoint_every` s holds all prognostic state; `resume=True`
  continues from it and gives the same result as an uninterrupted run;
- SIGINT writes a checkpoint and raises KeyboardInterrupt (the CLI exits 130);
- a divergence keeps the partial file and names the last good checkpoint.
"""

from __future__ import annotations

import json
import math
import signal
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from . import io, solver_revision
from .errors import DivergenceError, ScenarioError
from .scenario import LoadedScenario
from .simulation import Simulation


def default_output(loaded: LoadedScenario, out: str | Path | None) -> Path:
    if out is None:
        return Path("results") / f"{loaded.scenario.name}.h5"
    p = Path(out)
    # Anything not named *.h5 is a directory to write NAME.h5 into.
    return p if p.suffix == ".h5" else p / f"{loaded.scenario.name}.h5"


def root_attributes(sim: Simulation) -> dict:
    s, d = sim.scenario, sim.derived
    attrs = {
        "scenario": sim.loaded.text,
        "scenario_hash": sim.loaded.content_hash,
        "solver_revision": solver_revision(),
        "name": s.name,
        "fluid_model": sim.fluid.name,
        "dt": sim.dt,
        "steps_per_sample": sim.steps_per_sample,
        "reynolds": s.flow.reynolds,
        "controller": s.controller_kind,
        "derived": json.dumps({k: v for k, v in vars(d).items()}, default=str),
    }
    for k, v in sim.fluid.settings().items():
        attrs[f"fluid_{k}"] = v
    if sim.controller is not None and hasattr(sim.controller, "describe"):
        attrs["controller_settings"] = json.dumps(sim.controller.describe(), default=float)
    return attrs


@contextmanager
def _interrupt_guard():
    """Turn SIGINT into a flag checked between steps, so a checkpoint can be written."""
    flag = {"hit": False}
    if sys.platform == "win32" or not _in_main_thread():
        yield flag
        return

    def handler(signum, frame):
        flag["hit"] = True

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)


def _in_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


class Interrupted(KeyboardInterrupt):
    def __init__(self, checkpoint: Path):
        super().__init__(str(checkpoint))
        self.checkpoint = checkpoint


def run(
    loaded: LoadedScenario,
    out: str | Path | None = None,
    end: float | None = None,
    resume: bool = False,
    progress=None,
    fluid=None,
) -> tuple[Path, dict, Simulation]:
    """Run a scenario to its HDF5 file; returns (path, summary, simulation)."""
    final = default_output(loaded, out)
    loaded = with_end(loaded, end)
    sim = Simulation(loaded, fluid=fluid)
    ckpt = io.checkpoint_path(final)
    lock = io.OutputLock(final)
    _make_output_dir(final)
    lock.acquire()
    try:
        return final, _run_locked(sim, final, ckpt, resume, progress), sim
    finally:
        lock.release()


def with_end(loaded: LoadedScenario, end: float | None) -> LoadedScenario:
    """The scenario with time.end replaced by `--end` (None: unchanged)."""
    if end is None:
        return loaded
    from .scenario import with_overrides

    if end <= 0:
        raise ScenarioError(f"--end: {end} is not allowed: must be > 0")
    return with_overrides(loaded, **{"time.end": float(end)})


def _make_output_dir(final: Path) -> None:
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        from .errors import OutputError

        raise OutputError(
            f"cannot create output directory {final.parent}: {exc.strerror}"
        ) from None


def _run_locked(sim: Simulation, final: Path, ckpt: Path, resume: bool, progress) -> dict:
    old_snapshots = []
    if resume:
        if not ckpt.exists():
            raise ScenarioError(f"--resume: no checkpoint {ckpt} to resume from")
        sim.restore(io.load_checkpoint(ckpt))
        old_snapshots = io.read_snapshots(io.partial_path(final), until=sim.t)
    writer = io.ResultWriter(
        final, root_attributes(sim), neurons=sim.neurons, grid=sim.fluid.grid()
    )
    try:
        # Replay what the checkpoint holds, so the new partial file is complete up to sim.t.
        for k, row in enumerate(sim.sampler.rows):
            w = sim.sampler.w_hat[k] if sim.neurons else None
            writer.sample(dict(zip(sim.sampler.names, row)), w)
        for t, fields in old_snapshots:
            writer.snapshot(t, fields)
        last_ckpt = {"path": ckpt if resume else None, "t": sim.t if resume else math.nan}

        def write_checkpoint(s: Simulation) -> None:
            writer.flush()
            io.save_checkpoint(ckpt, s.state())
            last_ckpt.update(path=ckpt, t=s.t)

        with _interrupt_guard() as flag:

            def tick(t, k):
                if progress is not None:
                    progress(t, k)
                if flag["hit"]:
                    raise KeyboardInterrupt

            try:
                sim.run(writer=writer, progress=tick, checkpoint=write_checkpoint)
            except KeyboardInterrupt:
                write_checkpoint(sim)
                writer.close()
                raise Interrupted(ckpt) from None
            except DivergenceError as exc:
                writer.close()
                where = (
                    f"; last good checkpoint {last_ckpt['path']} (t = {last_ckpt['t']:.6g} s)"
                    if last_ckpt["path"]
                    else "; no checkpoint was written"
                )
                raise DivergenceError(
                    f"{exc}{where}; partial time series kept in {writer.partial}",
                    t=exc.t,
                    step=exc.step,
                    cfl=exc.cfl,
                ) from None
        summary = sim.summary()
        summary["wall_time_s"] = sim.wall_time
        summary["steps"] = sim.step_index
        writer.finalize(
            {k: (np.nan if v is None else v) for k, v in summary.items()},
            {"wall_time_s": sim.wall_time, "finished": time.strftime("%Y-%m-%dT%H:%M:%S")},
        )
        ckpt.unlink(missing_ok=True)
        return summary
    except BaseException:
        writer.close()
        raise

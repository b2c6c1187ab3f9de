"""Where a run's result goes, whether that place may be used, and whether a result there
can be reused (vivsim.simulation): checked by `vivsim run` for all its outputs before the
first run, and by the runner."""

from __future__ import annotations

import json
from pathlib import Path

from vivsim._version import __version__
from vivsim.common.errors import ScenarioError, one_line
from vivsim.common.paths import check_parents
from vivsim.output import result_file as io
from vivsim.output.provenance import solver_revision
from vivsim.scenario import LoadedScenario


def default_output(loaded: LoadedScenario, out: str | Path | None) -> Path:
    if out is None:
        return Path("results") / f"{loaded.scenario.name}.h5"
    p = Path(out)
    # Anything not named *.h5 is a directory to write NAME.h5 into.
    return p if p.suffix == ".h5" else p / f"{loaded.scenario.name}.h5"


def check_output(final: Path, ckpt: Path, resume: bool, force: bool) -> None:
    """Refuse, before anything is written, an output path that cannot or must not be used."""
    shown = one_line(final)
    if final.is_dir():
        raise ScenarioError(
            f"--out: '{shown}' is an existing directory, not allowed as a result file; "
            "name a .h5 file, or a directory without the .h5 suffix"
        )
    check_parents(final, "--out")
    if resume and not ckpt.exists():
        raise ScenarioError(f"--resume: no checkpoint {one_line(ckpt)} to resume from")
    if final.exists() and not force and not resume:  # resuming continues an asked-for run
        what = ("holds another run (another scenario, input file, end time or vivsim "
                "version)" if _is_result(final) else "is not a vivsim result file")
        raise ScenarioError(
            f"--out: '{shown}' already exists and {what}; not overwritten: give --force to "
            "replace it"
        )


def _is_result(path: Path) -> bool:
    """Whether `path` is an HDF5 file that vivsim wrote (its root attributes say so)."""
    try:
        import h5py

        with h5py.File(path, "r") as h5:
            return "scenario_hash" in h5.attrs
    except Exception:  # noqa: BLE001 - not HDF5, unreadable: not a result
        return False


def completed_summary(final: Path, loaded: LoadedScenario, any_revision: bool = False
                      ) -> dict | None:  # fmt: skip
    """The summary of `final` if it is a completed run of this very scenario and solver.
    any_revision: of this scenario by whatever vivsim wrote it (`calibrate
    --reuse-any-revision`): the file's scenario text, resolved by today's schema (whose new
    keys take their defaults), must equal `loaded`."""
    if not final.is_file():
        return None
    try:
        res = io.Result(final)
        if any_revision:
            from vivsim.scenario import load_text

            same = load_text(str(res.attrs["scenario"])).content_hash == loaded.content_hash
            # ... made from the same input files (a file without the record: none named)
            same = same and json.loads(str(res.attrs.get("inputs", "{}"))) == loaded.inputs()
        else:
            same = res.attrs.get("scenario_hash") == loaded.content_hash
            same = same and res.attrs.get("solver_revision") == solver_revision()
            same = same and res.attrs.get("vivsim_version") == __version__
    except Exception:  # noqa: BLE001 - unreadable, or no longer a valid scenario: rerun
        return None
    if same and res.summary:
        return {k: (v.item() if hasattr(v, "item") else v) for k, v in res.summary.items()}
    return None


def with_end(loaded: LoadedScenario, end: float | None) -> LoadedScenario:
    """The scenario with time.end replaced by `--end` (None: unchanged)."""
    if end is None:
        return loaded
    from vivsim.scenario import with_overrides

    if end <= 0:
        raise ScenarioError(f"--end: {end} is not allowed: must be > 0")
    return with_overrides(loaded, **{"time.end": float(end)})

"""Figures of one run (`vivsim plot`) and the vorticity animation (`vivsim animate`).

A result file is untrusted input: its datasets are checked before plotting (a missing or
misshapen one is a ScenarioError, exit 2), and figure names are made from its `name`
attribute reduced to [A-Za-z0-9_.-], so that every figure lands inside the output directory.
Figures follow vivsim.post.style (single column, 8 pt, legends below the axes, PNG + PDF).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from vivsim.common.errors import OutputError, ScenarioError, one_line  # noqa: E402
from vivsim.common.paths import check_file  # noqa: E402
from vivsim.output.result_file import Result, output_directory  # noqa: E402
from vivsim.post.style import figure, legend_below, mark_switches, save, styled  # noqa: E402

#: time series every plot needs
REQUIRED_SERIES = ("t", "x", "y", "cl", "cd")


def safe_stem(name: object, fallback: str = "result") -> str:
    """A file-name stem from untrusted text: no separators, no leading dot, <= 100 chars."""
    stem = re.sub(r"[^A-Za-z0-9_.-]", "_", str(name))[:100].lstrip(".")
    return stem or fallback


def check_plottable(res: Result) -> None:
    """ScenarioError naming what is missing or misshapen in the result's time series."""
    ts = res.timeseries
    missing = [k for k in REQUIRED_SERIES if k not in ts]
    if missing:
        raise ScenarioError(
            f"'{res.path}' is not a plottable vivsim result: dataset timeseries/{missing[0]} "
            "is missing"
        )
    n = np.shape(ts["t"])[0] if np.ndim(ts["t"]) == 1 else -1
    for k in REQUIRED_SERIES + (("u",) if "u" in ts else ()):
        a = ts[k]
        if np.ndim(a) != 1 or len(a) != n or a.dtype.kind not in "fiu":
            raise ScenarioError(
                f"'{res.path}' is not a plottable vivsim result: dataset timeseries/{k} has "
                f"shape {np.shape(a)} and type {a.dtype}, expected ({max(n, 1)},) numbers"
            )
    if n < 1:
        raise ScenarioError(f"'{res.path}' is not a plottable vivsim result: it holds no samples")


def _switch_times(res: Result) -> dict[str, float]:
    """Controller and uncertainty switch-on times, read from the scenario stored in the file
    (through the bounded scenario parser: the file may be anyone's)."""
    from vivsim.common.parameters import default_of
    from vivsim.common.yaml_input import parse_yaml
    from vivsim.control.base import DEFAULT_START
    from vivsim.control.uncertainty import UncertaintyParameters

    try:
        data = parse_yaml(res.scenario_text)
    except ScenarioError:
        return {}
    marks = {}
    ctrl = data.get("controller") if isinstance(data.get("controller"), dict) else {}
    unc = data.get("uncertainty")
    try:
        if ctrl.get("kind", "none") != "none":
            marks["controller on"] = float(ctrl.get("start", DEFAULT_START))
        if unc is not None:
            unc = unc if isinstance(unc, dict) else {}
            default = default_of(UncertaintyParameters, "start")
            marks["uncertainty on"] = float(unc.get("start", default))
    except (TypeError, ValueError):
        return {}
    return marks


def plot_result(res: Result, out: Path | None = None, pdf: bool = False) -> list[Path]:
    """The run's figures in `out` (default: beside the file, in a folder named after it),
    each as PNG (300 dpi), and PDF beside it if `pdf`; returns the paths written."""
    check_plottable(res)
    out = output_directory(Path(out) if out is not None else res.path.with_suffix(""),
                           "the figures need")
    ts = res.timeseries
    name = safe_stem(res.attrs.get("name", res.path.stem), safe_stem(res.path.stem))
    marks = _switch_times(res)
    paths: list[Path] = []

    def done(fig, stem, legend=True):
        if legend and marks:
            legend_below(fig)
        paths.extend(_saved(save(fig, out / f"{name}_{stem}.png", pdf=pdf), pdf))

    with styled():
        for key, label in (("y", "cross-flow y / D"), ("x", "in-line x / D")):
            fig, ax = figure(2.2)
            ax.plot(ts["t"], ts[key])
            mark_switches(ax, marks)
            ax.set(xlabel="t (s)", ylabel=label, title=name)
            done(fig, key)
        paths.extend(_saved(_orbit(res, marks, out / f"{name}_orbit.png", pdf), pdf))
        fig, axes = figure(3.2, 2, 1, sharex=True)
        axes[0].plot(ts["t"], ts["cl"])
        axes[0].set(ylabel="$C_L$", title=f"{name}: force coefficients")
        axes[1].plot(ts["t"], ts["cd"], color="C1")
        axes[1].set(xlabel="t (s)", ylabel="$C_D$")
        for ax in axes:
            mark_switches(ax, marks)
        done(fig, "forces")
        if "controller on" in marks and "u" in ts:
            fig, ax = figure(2.2)
            ax.plot(ts["t"], ts["u"])
            mark_switches(ax, marks)
            ax.set(xlabel="t (s)", ylabel="$u = f_C$ (N/m)", title=f"{name}: control command")
            done(fig, "u")
    return paths


def _saved(png: Path, pdf: bool) -> list[Path]:
    return [png, png.with_suffix(".pdf")] if pdf else [png]


def _orbit(res: Result, marks: dict, path: Path, pdf: bool) -> Path:
    """x-y orbit over the second half of the free vibration, both axes in D, equal scale."""
    ts = res.timeseries
    free_end = marks.get("controller on", ts["t"][-1])
    w = (ts["t"] >= 0.5 * free_end) & (ts["t"] <= free_end)
    fig, ax = figure(3.2)
    ax.plot(ts["x"][w] - ts["x"][w].mean(), ts["y"][w])
    ax.set(xlabel="x - mean(x) (D)", ylabel="y (D)", title="x-y orbit (free vibration)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.xaxis.set_major_locator(MaxNLocator(4))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.grid(True)
    return save(fig, path, pdf=pdf)


def draw_vorticity(ax, r, theta, omega, limit: float = 3.0, extent: float = 8.0):
    """Vorticity on the polar grid, diverging colormap, the cylinder drawn at the origin:
    the grid moves with the body, so the axes are the body-fixed frame (x - x_c, y - y_c)."""
    rr, tt = np.meshgrid(r, theta)
    x, y = rr * np.cos(tt), rr * np.sin(tt)
    keep = r <= extent * 1.5
    x, y, omega = x[:, keep], y[:, keep], omega[:, keep]
    # close the periodic direction
    x, y, omega = (np.vstack([a, a[:1]]) for a in (x, y, omega))
    levels = np.linspace(-limit, limit, 41)
    cs = ax.contourf(x, y, np.clip(omega, -limit, limit), levels=levels, cmap="RdBu_r")
    ax.add_patch(plt.Circle((0, 0), 0.5, color="0.3", zorder=3))
    ax.set_aspect("equal")
    ax.set_xlim(-2, extent)
    ax.set_ylim(-3, 3)
    ax.set(xlabel="$(x - x_c)$ / D, body-fixed", ylabel="$(y - y_c)$ / D")
    return cs


ANIMATION_SUFFIXES = (".gif", ".mp4")


def check_animation_path(out: Path | None) -> None:
    """An animation's --out: a .gif, or a .mp4 where ffmpeg exists (exit 2 otherwise)."""
    if out is None:
        return
    check_file(out, "--out", ANIMATION_SUFFIXES)
    if Path(out).suffix.lower() == ".mp4" and shutil.which("ffmpeg") is None:
        raise ScenarioError(f"--out: '{one_line(out)}' needs ffmpeg, which is not installed; "
                            "give a .gif")  # fmt: skip


def animate_vorticity(res: Result, out: Path | None = None, fps: int = 8) -> Path:
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    check_animation_path(out)

    if not res.has_fields or res.grid is None or len(res.field_times) == 0:
        raise ScenarioError(
            f"'{res.path}' has no field snapshots (run with output.fields_every > 0 and the "
            "navier-stokes model)"
        )
    _check_fields(res)
    use_mp4 = shutil.which("ffmpeg") is not None
    out = Path(out) if out else res.path.with_suffix(".mp4" if use_mp4 else ".gif")
    fig, ax = plt.subplots(figsize=(7, 3.5))
    r, theta = res.grid["r"], res.grid["theta"]

    def frame(k):
        ax.clear()
        draw_vorticity(ax, r, theta, res.field("vorticity", k))
        ax.set_title(f"vorticity, t = {res.field_times[k]:.1f} s")

    anim = FuncAnimation(fig, frame, frames=len(res.field_times))
    writer = FFMpegWriter(fps=fps) if out.suffix.lower() == ".mp4" else PillowWriter(fps=fps)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        anim.save(out, writer=writer, dpi=100)
    except OSError as exc:
        raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return out


def _check_fields(res: Result) -> None:
    import h5py

    r, theta = res.grid.get("r"), res.grid.get("theta")
    with h5py.File(res.path, "r") as h5:
        ds = h5["fields"].get("vorticity") if isinstance(h5["fields"], h5py.Group) else None
        shape = getattr(ds, "shape", None)
    n_theta = len(theta) if theta is not None else -1
    want = (len(res.field_times), n_theta, len(r) if r is not None else -1)
    if shape is None or tuple(shape) != want:
        raise ScenarioError(
            f"'{res.path}' is not an animatable vivsim result: fields/vorticity has shape "
            f"{shape}, expected {want}"
        )

"""`vivsim identify`: a flow actuator's static gain and lag from a step in its command."""

from __future__ import annotations

import sys

try:  # Ctrl-C while the libraries load: no traceback
    from pathlib import Path
    from typing import Optional

    import typer

    from vivsim.cli.app import SetOption, _load, app
    from vivsim.cli.common import exit_codes, parse_sets, say
    from vivsim.common.errors import ScenarioError
except KeyboardInterrupt:
    sys.stderr.write("interrupted\n")
    raise SystemExit(130) from None


@app.command()
def identify(
    scenario: Path = typer.Argument(..., help="scenario with a flow actuator, no controller"),
    step: float = typer.Option(..., "--step", help="the command's step (the command's unit)"),
    at: Optional[float] = typer.Option(None, "--at", min=0.0,
                                       help="time of the step (s); default time.end / 2"),
    out: Optional[Path] = typer.Option(None, "--out", help="write the actuator keys (YAML)"),
    sets: Optional[list[str]] = SetOption,
):
    """Run the scenario's open-loop command, step it by --step at --at, and fit the lift's
    answer: the static gain (N/m per unit command, `actuator.gain`) and a first-order lag
    (`controller.lqr.lag`), the transfer function lift = G c / (tau s + 1) from command to
    lift. The shedding before the step sets the fitted oscillation (vivsim.post.identify)."""
    with exit_codes():
        from vivsim.post.identify import fit_step

        loaded = _load(scenario, parse_sets(sets))
        t_step = _checked(loaded.scenario, scenario, step, at, out)
        t, lift, t_step = _step_response(loaded, step, t_step)
        fit = fit_step(t, lift, t_step, step, _shedding_frequency(t, lift, t_step))
        s = loaded.scenario
        say(f"identify {s.name}: a step of {step:g} in the command at t = {t_step:g} s moves "
            f"the mean lift by {fit.gain * step:.4g} N/m: actuator.gain {fit.gain:.4g} N/m per "
            f"unit command, first-order lag {fit.tau:.3g} s (R^2 {fit.r_squared:.3f}; shedding "
            f"period {fit.period:.3g} s before the step); lift = {fit.gain:.4g} c / "
            f"({fit.tau:.3g} s + 1)")
        if out is not None:
            _write_atomic(out, f"# vivsim identify {scenario} --step {step:g} --at {t_step:g}: "
                           f"lift = {fit.gain:.4g} c / ({fit.tau:.4g} s + 1)\n"
                           f"actuator:\n  gain: {fit.gain:.6g}   # N/m of lift per unit "
                           f"command\ncontroller:\n  lqr:\n    lag: {fit.tau:.6g}   # s, "
                           f"the LQR's design includes it\n")


def _write_atomic(path: Path, text: str) -> None:
    """The whole file or none of it (a partial file beside it is replaced into place)."""
    import os

    partial = path.with_name(f".{path.name}.partial")
    partial.write_text(text)
    os.replace(partial, path)


def _checked(s, scenario: Path, step: float, at: float | None, out: Path | None) -> float:
    """The step's time, once every argument is checked (ScenarioError: one line)."""
    import math

    if not s.actuator.acts_on_flow or s.controller_kind != "none":
        raise ScenarioError(f"identify: {scenario} needs actuator.kind rotation or jets and "
                            "no controller (the step is an open-loop command)")
    if step == 0.0 or not math.isfinite(step):
        raise ScenarioError(f"--step: {step:g} is not allowed; give a nonzero step")
    t_step = s.time.end / 2 if at is None else at
    if not 0.0 < t_step < s.time.end:
        raise ScenarioError(f"--at: {t_step:g} must lie inside (0, time.end = {s.time.end:g})")
    if out is not None and (out.exists() or not out.parent.is_dir()):
        what = "exists; nothing is overwritten" if out.exists() else "has no folder"
        raise ScenarioError(f"--out: '{out}' {what}")
    return t_step


def _step_response(loaded, step: float, t_step: float):
    """(t, lift, the step's time on the steps) of the open-loop command to t_step and
    the stepped one after it, one time step for both (the larger command's)."""
    from vivsim.scenario import with_overrides
    from vivsim.simulation.loop import Simulation
    from vivsim.simulation.progress import run_progress
    from vivsim.simulation.schedules import TimeInterval

    s = loaded.scenario
    stepped = with_overrides(loaded, **{"actuator.command.mean": s.actuator.command.mean + step})
    dt = min(Simulation(loaded).dt, Simulation(stepped).dt)
    first = Simulation(with_overrides(loaded, **{"fluid.dt": dt}))
    with run_progress(f"identify {s.name}", s.time.end, False) as bar:
        def show(sim):
            if bar is not None:
                bar(sim.t, sim.step_index)

        first.add_callback(show, TimeInterval(1.0))
        first.run(end=t_step)
        second = first.fork(with_overrides(stepped, **{"fluid.dt": dt}))
        second.add_callback(show, TimeInterval(1.0))
        second.run()
    ts = second.timeseries()
    return ts["t"], ts["fy"], first.t


def _shedding_frequency(t, lift, t_step: float) -> float:
    """The lift's frequency over the second half before the step (0: no shedding)."""
    from vivsim.post.metrics import dominant_frequency

    half = (t >= 0.5 * t_step) & (t < t_step)
    amplitude = 0.5 * float(lift[half].max() - lift[half].min())
    if not amplitude > 1e-3 * max(abs(float(lift[half].mean())), 1e-12):
        return 0.0
    return dominant_frequency(t[half], lift[half])

"""The time loop: staggered fluid/structure coupling, then samples and the callbacks.

`Simulation.step` is the coupled algorithm (its docstring names each phase); `run` adds
what happens around each step, in a fixed order: the samples that the step completes,
then the callbacks on their schedules (vivsim.simulation.schedules: snapshots,
checkpoints, progress), after Oceananigans. The loop knows the fluid only through
vivsim.fluid.base.FluidModel, the body through vivsim.body.base.Body, the controller
through the body and `Controller.recorded`, and the file layout not at all: the recorded
names come from vivsim.output.schema. The time step is the fluid model's (its CFL target)
or `fluid.dt`, never shortened for the output: samples land exactly on t = k *
sample_every, interpolated inside the step at the scheme's order (vivsim.simulation
.sampling), so frequencies are not biased by jitter.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from vivsim.actuation import command as actuation
from vivsim.body.base import AxisValues, BodyMotion, LinearForce
from vivsim.common.errors import DivergenceError
from vivsim.common.units import FORCE_SCALE, MOMENT_SCALE
from vivsim.control.base import controllability_determinant
from vivsim.fluid.base import FluidForces
from vivsim.output.schema import TIMESERIES
from vivsim.post.metrics import summarize
from vivsim.scenario import LoadedScenario
from vivsim.scenario.physics import physics_warnings
from vivsim.simulation import build, sampling
from vivsim.simulation import state as continuation
from vivsim.simulation.schedules import Callback, step_count
from vivsim.simulation.state import State


@dataclass
class Sampler:
    """The run's time series in memory (small: ~16 floats a sample) for summary and checkpoint."""

    names: tuple[str, ...]
    rows: list = field(default_factory=list)
    #: the controller's recorded states, name -> one array per sample
    states: dict[str, list] = field(default_factory=dict)

    def arrays(self) -> dict[str, np.ndarray]:
        block = np.array(self.rows, dtype=float).reshape(-1, len(self.names))
        return {name: block[:, j] for j, name in enumerate(self.names)}


class Simulation:
    """Owns the loop and its stop conditions; the runner attaches writers and progress."""

    def __init__(self, loaded: LoadedScenario, fluid=None):
        s = loaded.scenario
        self.loaded, self.scenario = loaded, s
        p = build.parts(s, fluid)
        self.derived, self.fluid, self.body = p.derived, p.fluid, p.body
        self.controller, self.uncertainty = p.controller, p.uncertainty
        self.dt = build.time_step(s, self.fluid)
        self.sample_every = s.time.sample_every
        #: samples per step, for the file's attributes (not an integer in general)
        self.steps_per_sample = self.sample_every / self.dt
        self.fluid.set_time_step(self.dt)
        self.n_steps = step_count(s.time.end, self.dt)
        q, values = self.body.initial()
        z = np.zeros(self.controller.n_states if self.controller else 0)
        self.state = State(0, q, z, values, FluidForces(0.0, 0.0))
        #: what the controller records per sample, name -> width (vivsim.output.schema)
        self.recorded = self.controller.recorded_sizes() if self.controller else {}
        self.sampler = Sampler(names=tuple(TIMESERIES), states={n: [] for n in self.recorded})
        #: where each sample goes besides the sampler: sink(row, states) (a result file)
        self.sample_sinks: list[Callable[[dict, dict], None]] = []
        #: called around the steps on their schedules, in the order added
        self.callbacks: list[Callback] = []
        self.wall_time = 0.0
        #: the scenario's physics warnings (vivsim.scenario.physics), one line each
        self.warnings: list[str] = physics_warnings(s, self.controller)

    # ------------------------------------------------------------------ state

    @property
    def t(self) -> float:
        return self.state.step * self.dt

    @property
    def step_index(self) -> int:
        return self.state.step

    def body_motion(self) -> BodyMotion:
        """The body's motion now, as the fluid takes it."""
        x, y, vx, vy = self.state.body
        v = self.state.values
        return BodyMotion(x, y, vx, vy, v.ax, v.ay)

    def samples_through(self, t: float) -> int:
        """How many samples a run holds once it has reached t (t = 0 is the first)."""
        return len(sampling.due(0, self.sample_every, t, self.dt, self.scenario.time.end))

    def controllability_det(self, t: float) -> float:
        """det M = -(b + Delta2)^2 at t (vivsim.control.base); nan without a controller."""
        if self.controller is None:
            return math.nan
        fraction = 0.0
        if self.uncertainty is not None and t >= self.uncertainty.start:
            fraction = self.uncertainty.actuator_fraction
        return controllability_determinant(self.derived.b, fraction)

    def add_callback(self, func: Callable, schedule, at_start: bool = False) -> None:
        """func(self) on `schedule` (vivsim.simulation.schedules), after the step's samples
        and the callbacks added before it; at step 0 too where `at_start`."""
        self.callbacks.append(Callback(func, schedule.steps(self.dt), at_start))

    def identity(self) -> str:
        return continuation.identity(self)

    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        return continuation.checkpoint_arrays(self)

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        continuation.restore(self, arrays)

    def fork(self, loaded: LoadedScenario) -> Simulation:
        return continuation.fork(self, loaded)

    def take_state(self, other: Simulation) -> None:
        continuation.take_state(self, other)

    # ------------------------------------------------------------------ the step

    def step(self) -> None:
        """One coupled step t -> t + dt, in the algorithm's order:

        1. switch-on: the controller starts at the first step with t >= its start, from
           the state and lift measured then;
        2. fluid: the flow advances with the body's motion at t (acceleration assumed
           constant) and returns the force, its added-mass sensitivity and the CFL;
        3. force history: G = F + m_a a*, linear in time over the step;
        4. body and controller: RK4 over the step, the added mass implicit (or a
           prescribed motion's exact state at t + dt);
        5. fluid correction: the flow takes the body's true end-of-step motion;
        6. the end-of-step force at the true acceleration, then the NaN/Inf check.
        """
        st, dt = self.state, self.dt
        t = st.step * dt
        lift = st.forces.fy  # what the body felt at t: the controller's sample
        z = st.z
        if self.controller is not None and not self.body.controller_active:
            if t >= self.controller.start - 1e-9 * dt:
                z = self.body.switch_on(st.body[1], st.body[3], lift)
        command = self._flow_command(t, z)
        assumed = self.body_motion()
        with _divergence_at(t + dt, st.step + 1, st.forces.cfl):
            raw = self.fluid.advance(t, dt, assumed)
        force, history = _force_history(raw, assumed, st.force_history)
        q, z, values = self.body.advance(t, dt, st.body, z, force, lift)
        self.fluid.correct(BodyMotion(q[0], q[1], q[2], q[3], values.ax, values.ay))
        self.state = State(st.step + 1, q, z, values, _felt_force(force, values, raw),
                           history, command)  # fmt: skip
        self._check_finite()

    def _flow_command(self, t: float, z: np.ndarray) -> float:
        """A flow actuator's command over the step t -> t + dt, given to the fluid (0
        without one): the open-loop schedule at the step's end, where the wall takes it,
        or the controller's output at the step's start from what it measures then (sample
        and hold; 0 before it switches on), as the actuator's command."""
        a = self.scenario.actuator
        if not a.acts_on_flow:
            return 0.0
        if self.controller is None:
            command = actuation.within_limit(a, actuation.open_loop(a, t + self.dt))
        elif self.body.controller_active:
            st = self.state
            u = self.controller.evaluate(t, st.body[1], st.body[3], st.forces.fy, z,
                                         rates=False).u
            command = actuation.from_controller(a, u)
        else:
            command = 0.0
        self.fluid.actuate(command)
        return command

    def _initial_acceleration(self) -> None:
        """Consistent a(0) and F(0) where the model knows its force at t = 0 (the wake
        oscillator); a CFD impulsive start has none, and the first step holds its force."""
        force = self.fluid.initial_force(self.body_motion())
        if force is None:
            return
        m_a = force.added_mass
        held = LinearForce.constant(force.fx, force.fy, m_a)  # body.a = 0: F is G here
        st = self.state
        values = self.body.values(0.0, st.body, st.z, held)
        felt = FluidForces(force.fx - m_a * values.ax, force.fy - m_a * values.ay, m_a)
        # G at t = 0, a step before t + dt
        self.state = State(st.step, st.body, st.z, values, felt, np.array([force.fx, force.fy]))

    def _check_finite(self) -> None:
        st = self.state
        f = st.forces
        x, y, vx, vy = st.body
        if not all(map(math.isfinite, (x, y, vx, vy, f.fx, f.fy))):
            raise DivergenceError(
                f"the solution diverged (NaN/Inf) at t = {self.t:.6g} s, step {st.step}, "
                f"CFL = {f.cfl:.3g}",
                t=self.t, step=st.step, cfl=f.cfl,
            )  # fmt: skip

    # ------------------------------------------------------------------ samples

    def point(self, state: State | None = None) -> tuple[dict, dict]:
        """The recorded row and controller states of a step's end (default: the current)."""
        st = self.state if state is None else state
        t, (x, y, vx, vy), v, f = st.step * self.dt, st.body, st.values, st.forces
        row = {
            "t": t, "x": x, "y": y, "vx": vx, "vy": vy,
            "ax": v.ax, "ay": v.ay, "fx": f.fx, "fy": f.fy,
            "cd": f.fx / FORCE_SCALE, "cl": f.fy / FORCE_SCALE,
            "u": v.u, "delta": v.delta, "delta_hat": v.delta_hat,
            "controllability_det": self.controllability_det(t),
            "command": st.command, "mz": f.mz, "cm": f.mz / MOMENT_SCALE,
            "actuator_power": f.power,
        }  # fmt: skip
        states = self.controller.recorded(st.z) if self.recorded else {}
        return row, {k: np.array(v) for k, v in states.items()}

    def _emit(self, row: dict, states: dict) -> None:
        self.sampler.rows.append(tuple(row[n] for n in self.sampler.names))
        for name, value in states.items():
            self.sampler.states[name].append(value)
        for sink in self.sample_sinks:
            sink(row, states)

    def _record_step(self, start: State) -> None:
        """The samples t_k = k sample_every that the step just taken (from `start` to the
        current state) completes, interpolated between its two ends. Rows are built only
        for a step with samples."""
        end = self.state
        t0, t1 = start.step * self.dt, end.step * self.dt
        due = sampling.due(len(self.sampler.rows), self.sample_every, t1, self.dt,
                           self.scenario.time.end)  # fmt: skip
        if not due:
            return
        before, after = self.point(start), self.point(end)
        for k in due:
            t_k = k * self.sample_every
            s = (t_k - t0) / (t1 - t0)
            row = sampling.interpolate(before[0], after[0], s, self.dt)
            row["t"], row["controllability_det"] = t_k, self.controllability_det(t_k)
            exact = self.body.exact(t_k)
            if exact is not None:  # a prescribed motion is known exactly at t_k
                q, row["ax"], row["ay"] = exact
                row["x"], row["y"], row["vx"], row["vy"] = q
            self._emit(row, sampling.interpolate_states(before[1], after[1], s))

    # ------------------------------------------------------------------ the loop

    def run(self, end: float | None = None) -> None:
        """Advance to `end` (default: time.end): each step, then its samples, then the
        callbacks that are due. At step 0: the initial sample and the `at_start` ones."""
        n_end = self.n_steps if end is None else min(self.n_steps, round(end / self.dt))
        if self.state.step == 0:
            self._initial_acceleration()
            self._emit(*self.point())
            for callback in self.callbacks:
                if callback.at_start and callback.steps > 0:
                    callback.func(self)
        start = _time.perf_counter()
        try:
            while self.state.step < n_end:
                before = self.state
                self.step()
                self._record_step(before)
                k = self.state.step
                for callback in self.callbacks:
                    if callback.due(k):
                        callback.func(self)
        finally:
            self.wall_time += _time.perf_counter() - start

    def timeseries(self) -> dict[str, np.ndarray]:
        return self.sampler.arrays()

    def summary(self) -> dict:
        """The run's metrics (vivsim.post.metrics); `warnings` holds the physics warnings
        and then the metrics' own (`metric_warnings`), '; '-separated."""
        start = self.controller.start if self.controller is not None else None
        out = summarize(self.timeseries(), self.derived.natural_frequency, start,
                        self.body.steady_from, self.scenario.actuator.acts_on_flow)
        out["metric_warnings"] = out["warnings"]
        out["warnings"] = "; ".join([*self.warnings, *filter(None, [out["warnings"]])])
        return out


class _divergence_at:  # noqa: N801 - used as a function: `with _divergence_at(...):`
    """A fluid model's DivergenceError, restated with the run's time, step and CFL (a plain
    class: entered every step, where a generator-based context manager costs ~2 us more)."""

    __slots__ = ("t", "step", "last_cfl")

    def __init__(self, t: float, step: int, last_cfl: float):
        self.t, self.step, self.last_cfl = t, step, last_cfl

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        if kind is None or not issubclass(kind, DivergenceError):
            return False
        cfl = exc.cfl if math.isfinite(exc.cfl) else self.last_cfl
        raise DivergenceError(
            f"the solution diverged at t = {self.t:.6g} s, step {self.step}, CFL = {cfl:.3g} "
            f"({exc})", t=self.t, step=self.step, cfl=cfl,
        ) from None  # fmt: skip


def _force_history(raw: FluidForces, assumed: BodyMotion, previous: np.ndarray | None
                   ) -> tuple[LinearForce, np.ndarray]:  # fmt: skip
    """The acceleration-free force G = F + m_a a* over the step, linear in time through
    this step's value (at the fraction `raw.time` of the step) and the last one's
    (`previous`, a step before); returns it and this step's G (the next one's history)."""
    m_a = raw.added_mass
    a_x = assumed.ax if raw.assumed_ax is None else raw.assumed_ax
    a_y = assumed.ay if raw.assumed_ay is None else raw.assumed_ay
    gx, gy = raw.fx + m_a * a_x, raw.fy + m_a * a_y
    if previous is None:  # first step of an impulsive start: no history, hold it
        sx = sy = 0.0
    else:  # the last value lies one step before this one
        sx, sy = gx - previous[0], gy - previous[1]
    before, after = raw.time, 1.0 - raw.time
    force = LinearForce(gx - before * sx, gy - before * sy, gx + after * sx, gy + after * sy,
                        added_mass=m_a)  # fmt: skip
    return force, np.array([gx, gy])


def _felt_force(force: LinearForce, values: AxisValues, raw: FluidForces) -> FluidForces:
    """The force at the step's end at the true acceleration (its added-mass part was
    implicit): F(t + dt) = G(1) - m_a a(t + dt); the step's CFL, torque and power."""
    gx1, gy1 = force.at(1.0)
    m_a = force.added_mass
    return FluidForces(gx1 - m_a * values.ax, gy1 - m_a * values.ay, m_a, raw.cfl,
                       mz=raw.mz, power=raw.power)

"""The time loop: staggered fluid/structure coupling, sampling, snapshots, checkpoints.

`Simulation.step` is the coupled algorithm (its docstring names each phase); `run` adds
the schedules: progress, then samples, snapshots and checkpoints (cf. Oceananigans). The
loop knows the fluid only through vivsim.fluid.base.FluidModel, the controller only
through the structure (vivsim.structure) and `Controller.recorded`, and the file layout
not at all: the recorded names come from vivsim.schema. The time step is the fluid
model's (its CFL target) or `fluid.dt`, never shortened for the output: samples land
exactly on t = k * sample_every, interpolated inside the step at the scheme's order
(vivsim.sampling), so frequencies are not biased by jitter.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from vivsim.body.base import AxisValues, BodyMotion, LinearForce
from vivsim.body.motion import PrescribedMotion
from vivsim.body.spring import Axis, Structure
from vivsim.common.errors import DivergenceError
from vivsim.common.units import FORCE_SCALE
from vivsim.fluid import FluidForces, make_fluid_model
from vivsim.output.schema import TIMESERIES
from vivsim.scenario import Derived, LoadedScenario, derive
from vivsim.simulation import sampling
from vivsim.simulation.state import Continuation


def fit_time_step(dt_target: float, interval: float) -> tuple[float, int]:
    """Largest dt <= dt_target that divides `interval` exactly, and the steps per interval
    (0.1's rule, which cost up to 20 % of a run; kept for scripts that call it)."""
    n = max(1, math.ceil(interval / dt_target - 1e-9))
    return interval / n, n


def step_count(end: float, dt: float) -> int:
    """Steps to reach `end`: the last one ends at or just after it (samples stop at end)."""
    return max(1, math.ceil(end / dt - 1e-9))


def every(interval: float, dt: float) -> int:
    """Steps between events of a schedule (0 = never)."""
    return 0 if interval <= 0 else max(1, round(interval / dt))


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


class Simulation(Continuation):
    """Owns the loop and its stop conditions; the CLI attaches writers and progress."""

    def __init__(self, loaded: LoadedScenario, fluid=None):
        s = loaded.scenario
        self.loaded = loaded
        self.scenario = s
        self.derived: Derived = derive(s)
        self.fluid = fluid if fluid is not None else make_fluid_model(s)
        dt_target = self.fluid.stable_dt() if s.fluid.dt == "auto" else float(s.fluid.dt)
        self.dt = dt_target
        self.sample_every = s.time.sample_every
        #: samples per step, for the file's attributes (not an integer in general)
        self.steps_per_sample = self.sample_every / self.dt
        self.fluid.set_time_step(self.dt)
        self.n_steps = step_count(s.time.end, self.dt)
        self.steps_per_field = every(s.output.fields_every, self.dt)
        self.steps_per_checkpoint = every(s.output.checkpoint_every, self.dt)
        self.controller, self.uncertainty = _control_parts(s, self.derived)
        d = self.derived
        dof = s.structure.dof
        self.structure = Structure(
            mass=d.mass if dof else 1.0,
            x=Axis("x" in dof, d.stiffness_x if dof else 0.0, d.damping_x),
            y=Axis("y" in dof, d.stiffness_y if dof else 0.0, d.damping_y),
            substeps=s.structure.substeps,
            controller=self.controller,
            uncertainty=self.uncertainty,
        )
        ini = s.structure.initial
        free = (("x" in dof), ("y" in dof))
        self.q = np.array(
            [ini.x * free[0], ini.y * free[1], ini.vx * free[0], ini.vy * free[1]], dtype=float
        )
        self.values = AxisValues(0.0, 0.0, 0.0, 0.0, 0.0)
        #: a prescribed motion (structure.motion), which then replaces the springs; or None
        self.motion = None
        if s.structure.motion is not None:
            self.motion = PrescribedMotion.from_parameters(s.structure.motion, s.flow.reynolds)
            self.structure = self.motion
            self.q, ax, ay = self.motion.state(0.0)
            self.values = AxisValues(0.0, 0.0, 0.0, ax, ay)
        self.z = np.zeros(self.controller.n_states if self.controller else 0)
        self.step_index = 0
        self.forces = FluidForces(0.0, 0.0)
        #: what the controller records per sample, name -> width (vivsim.schema)
        self.recorded = self.controller.recorded_sizes() if self.controller else {}
        self.sampler = Sampler(names=tuple(TIMESERIES), states={n: [] for n in self.recorded})
        self.wall_time = 0.0
        #: G = F + m_a a* of the last step (the force history's last value); None at first
        self.history_prev: np.ndarray | None = None

    # ------------------------------------------------------------------ state

    @property
    def t(self) -> float:
        return self.step_index * self.dt

    def body(self) -> BodyMotion:
        x, y, vx, vy = self.q
        return BodyMotion(x, y, vx, vy, self.values.ax, self.values.ay)

    def _row(self, end: tuple | None = None) -> dict:
        """The recorded row of a step's end (`_end()`; default: the current one)."""
        t, q, v, f, _ = self._end() if end is None else end
        return {
            "t": t, "x": q[0], "y": q[1], "vx": q[2], "vy": q[3],
            "ax": v.ax, "ay": v.ay, "fx": f.fx, "fy": f.fy,
            "cd": f.fx / FORCE_SCALE, "cl": f.fy / FORCE_SCALE,
            "u": v.u, "delta": v.delta, "delta_hat": v.delta_hat,
            "controllability_det": self.controllability_det(t),
        }  # fmt: skip

    def _end(self) -> tuple:
        """What a sample needs of the current step's end: (t, q, values, forces, z). A step
        replaces these objects and never changes them in place, so the tuple keeps them."""
        return self.t, self.q, self.values, self.forces, self.z

    def samples_through(self, t: float) -> int:
        """How many samples a run holds once it has reached t (t = 0 is the first)."""
        return len(sampling.due(0, self.sample_every, t, self.dt, self.scenario.time.end))

    def controllability_det(self, t: float) -> float:
        """det M = -(b + Delta2)^2 at t, the closed form of vivsim.control.controllability
        (sympy derives it there; a test checks the two agree); nan without a controller."""
        if self.controller is None:
            return math.nan
        fraction = 0.0
        if self.uncertainty is not None and t >= self.uncertainty.start:
            fraction = self.uncertainty.actuator_fraction
        return -((self.derived.b * (1.0 + fraction)) ** 2)

    # ------------------------------------------------------------------ the step

    def step(self) -> None:
        """One coupled step t -> t + dt, in the algorithm's order:

        1. switch-on: the controller starts at the first step with t >= its start, from
           the state and lift measured then;
        2. fluid: the flow advances with the body's motion at t (acceleration assumed
           constant) and returns the force, its added-mass sensitivity and the CFL;
        3. force history: G = F + m_a a*, linear in time over the step;
        4. structure and controller: RK4 over the step, the added mass implicit (or a
           prescribed motion's exact state at t + dt);
        5. fluid correction: the flow takes the body's true end-of-step motion;
        6. the end-of-step force at the true acceleration, then the NaN/Inf check.
        """
        t, dt = self.t, self.dt
        lift = self.forces.fy  # what the body felt at t: the controller's sample
        if self.controller is not None and not self.structure.controller_active:
            if t >= self.controller.start - 1e-9 * dt:
                self.z = self.structure.switch_on(self.q[1], self.q[3], lift)
        assumed = self.body()
        with _divergence_at(t + dt, self.step_index + 1, self.forces.cfl):
            raw = self.fluid.advance(t, dt, assumed)
        force = self._force_history(raw, assumed)
        q, z, values = self.structure.advance(t, dt, self.q, self.z, force, lift)
        self.fluid.correct(BodyMotion(q[0], q[1], q[2], q[3], values.ax, values.ay))
        self.forces = _felt_force(force, values, raw.cfl)
        self.q, self.z, self.values = q, z, values
        self.step_index += 1
        self._check_finite()

    def _force_history(self, raw: FluidForces, assumed: BodyMotion) -> LinearForce:
        """The acceleration-free force G = F + m_a a* over the step, linear in time through
        this step's value (at the fraction `raw.time` of the step) and the last one's."""
        m_a = raw.added_mass
        a_x = assumed.ax if raw.assumed_ax is None else raw.assumed_ax
        a_y = assumed.ay if raw.assumed_ay is None else raw.assumed_ay
        gx, gy = raw.fx + m_a * a_x, raw.fy + m_a * a_y
        if self.history_prev is None:  # first step of an impulsive start: no history, hold it
            sx = sy = 0.0
        else:  # the last value lies one step before this one
            sx, sy = gx - self.history_prev[0], gy - self.history_prev[1]
        self.history_prev = np.array([gx, gy])
        before, after = raw.time, 1.0 - raw.time
        return LinearForce(gx - before * sx, gy - before * sy, gx + after * sx, gy + after * sy,
                           added_mass=m_a)

    def _initial_acceleration(self) -> None:
        """Consistent a(0) and F(0) where the model knows its force at t = 0 (the wake
        oscillator); a CFD impulsive start has none, and the first step holds its force."""
        force = self.fluid.initial_force(self.body())
        if force is None:
            return
        m_a = force.added_mass
        held = LinearForce.constant(force.fx, force.fy, m_a)  # body.a = 0: F is G here
        values = self.structure.values(0.0, self.q, self.z, held)
        self.values = values
        self.forces = FluidForces(force.fx - m_a * values.ax, force.fy - m_a * values.ay, m_a)
        self.history_prev = np.array([force.fx, force.fy])  # G at t = 0, a step before t + dt

    def _check_finite(self) -> None:
        f = self.forces
        x, y, vx, vy = self.q
        if not all(map(math.isfinite, (x, y, vx, vy, f.fx, f.fy))):
            raise DivergenceError(
                f"the solution diverged (NaN/Inf) at t = {self.t:.6g} s, step {self.step_index}, "
                f"CFL = {f.cfl:.3g}",
                t=self.t, step=self.step_index, cfl=f.cfl,
            )  # fmt: skip

    # ------------------------------------------------------------------ the loop

    def _point(self, end: tuple | None = None) -> tuple[dict, dict]:
        """The recorded row and controller states of a step's end (default: the current)."""
        end = self._end() if end is None else end
        states = self.controller.recorded(end[4]) if self.recorded else {}
        return self._row(end), {k: np.array(v) for k, v in states.items()}

    def _emit(self, row: dict, states: dict, writer) -> None:
        self.sampler.rows.append(tuple(row[n] for n in self.sampler.names))
        for name, value in states.items():
            self.sampler.states[name].append(value)
        if writer is not None:
            writer.sample(row, states)

    def record(self, writer=None) -> None:
        """A sample of the current state (t = 0)."""
        self._emit(*self._point(), writer)

    def _record_step(self, start: tuple, writer) -> tuple:
        """The samples t_k = k sample_every that the step just taken completes, interpolated
        between its two ends (`start`, the `_end()` before the step, and now); returns the
        step's end (the next step's start). Rows are built only for a step with samples."""
        end = self._end()
        due = sampling.due(len(self.sampler.rows), self.sample_every, end[0], self.dt,
                           self.scenario.time.end)  # fmt: skip
        if not due:
            return end
        before, after = self._point(start), self._point(end)
        t0, t1 = start[0], end[0]
        for k in due:
            t_k = k * self.sample_every
            s = (t_k - t0) / (t1 - t0)
            row = sampling.interpolate(before[0], after[0], s, self.dt)
            row["t"], row["controllability_det"] = t_k, self.controllability_det(t_k)
            if self.motion is not None:  # a prescribed motion is known exactly at t_k
                q, row["ax"], row["ay"] = self.motion.state(t_k)
                row["x"], row["y"], row["vx"], row["vy"] = q
            self._emit(row, sampling.interpolate_states(before[1], after[1], s), writer)
        return end

    def run(
        self,
        end: float | None = None,
        writer=None,
        progress: Callable[[float, int], None] | None = None,
        checkpoint: Callable[[Simulation], None] | None = None,
    ) -> None:
        """Advance to `end` (default: time.end), sampling into the writer."""
        n_end = self.n_steps if end is None else min(self.n_steps, round(end / self.dt))
        if self.step_index == 0:
            self._initial_acceleration()
            self.record(writer)
            self._snapshot(writer)
        start = _time.perf_counter()
        point = self._end()
        try:
            while self.step_index < n_end:
                self.step()
                k = self.step_index
                if progress is not None and k % 16 == 0:
                    progress(self.t, k)
                point = self._record_step(point, writer)
                if self.steps_per_field and k % self.steps_per_field == 0:
                    self._snapshot(writer)
                if checkpoint and self.steps_per_checkpoint and k % self.steps_per_checkpoint == 0:
                    checkpoint(self)
        finally:
            self.wall_time += _time.perf_counter() - start
        if progress is not None:
            progress(self.t, self.step_index)

    def _snapshot(self, writer) -> None:
        if writer is None or not self.steps_per_field:
            return
        fields = self.fluid.fields()
        if fields is not None:
            writer.snapshot(self.t, fields)

    def timeseries(self) -> dict[str, np.ndarray]:
        return self.sampler.arrays()

    def summary(self) -> dict:
        from vivsim.post.metrics import summarize

        start = self.controller.start if self.controller is not None else None
        forced = self.motion.steady_from if self.motion is not None else None
        return summarize(self.timeseries(), self.derived.natural_frequency, start, forced)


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


def _felt_force(force: LinearForce, values: AxisValues, cfl: float) -> FluidForces:
    """The force at the step's end at the true acceleration (its added-mass part was
    implicit): F(t + dt) = G(1) - m_a a(t + dt)."""
    gx1, gy1 = force.at(1.0)
    m_a = force.added_mass
    return FluidForces(gx1 - m_a * values.ax, gy1 - m_a * values.ay, m_a, cfl)


def _control_parts(s, d: Derived):
    """The runtime controller and uncertainty of a scenario (None where it has none)."""
    controller = uncertainty = None
    if s.controller is not None and s.controller.kind != "none":
        from vivsim.control import controller_from_parameters
        from vivsim.control.base import NominalPlant

        plant = NominalPlant(mass=d.mass, stiffness=d.stiffness_y, damping=d.damping_y)
        controller = controller_from_parameters(s.controller, plant)
    if s.uncertainty is not None:
        from vivsim.control.uncertainty import Uncertainty

        uncertainty = Uncertainty.from_parameters(s.uncertainty, d.stiffness_y, d.b)
    return controller, uncertainty

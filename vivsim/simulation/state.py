"""A Simulation's state as arrays (checkpoints), its restore, and continuations: a fork
that runs another scenario from this one's state, a restart with another time step.

Mixed into vivsim.simulation.Simulation; kept apart so the loop's module reads as the
algorithm. The state is everything a run needs to continue bit for bit.
"""

from __future__ import annotations

import numpy as np

from vivsim._version import __version__
from vivsim.body.base import AxisValues
from vivsim.common.errors import ScenarioError
from vivsim.fluid import FluidForces


class Continuation:
    """State, restore, fork and take_state of vivsim.simulation.Simulation."""

    def identity(self) -> str:
        """What a checkpoint must match to be resumed: scenario content, dt and grid."""
        return f"{self.loaded.content_hash}|dt={self.dt!r}|{sorted(self.fluid.settings().items())}"

    def state(self) -> dict[str, np.ndarray]:
        f, n_names = self.forces, len(self.sampler.names)
        arrays = {
            "identity": np.array(self.identity()),
            "vivsim_version": np.array(__version__),
            "step_index": np.array(self.step_index),
            "q": self.q, "z": self.z,
            "values": np.array([getattr(self.values, n) for n in AxisValues.__dataclass_fields__]),
            "forces": np.array([f.fx, f.fy, f.added_mass, f.cfl]),
            "g_prev": np.array([]) if self.history_prev is None else self.history_prev,
            "controller_active": np.array(self.structure.controller_active),
            "samples": np.array(self.sampler.rows, dtype=float).reshape(-1, n_names),
            "wall_time": np.array(self.wall_time),
        }  # fmt: skip
        for name, width in self.recorded.items():  # e.g. "w_hat", as in 0.1 checkpoints
            arrays[name] = np.array(self.sampler.states[name], dtype=float).reshape(-1, width)
        arrays.update({f"fluid/{k}": v for k, v in self.fluid.state().items()})
        if self.controller is not None:
            arrays.update({f"controller/{k}": v for k, v in self.controller.state().items()})
        return arrays

    def fork(self, loaded):
        """A new Simulation of `loaded` that continues from this one's state at self.t.

        Valid when the two runs are the same up to now: the same fluid model, grid and
        time step, and `loaded`'s controller and uncertainty switch on at or after self.t
        (then the fork equals a straight run of `loaded` bit for bit). Used to run several
        controllers from one saturated free-vibration state (report, benchmarks)."""
        child = type(self)(loaded)
        s = loaded.scenario
        if child.dt != self.dt or child.fluid.settings() != self.fluid.settings():
            raise ScenarioError(
                f"cannot fork '{s.name}' from '{self.scenario.name}': another time step or grid"
            )
        # the controller switches on at the start of the first step with t >= start, the
        # uncertainty at any stage time >= start: what would have acted in a step taken
        dt = self.dt
        cutoff = {"controller": self.t - dt * (1 - 1e-9), "uncertainty": self.t - 1e-9 * dt}
        for part in ("controller", "uncertainty"):
            mine, theirs = (_acting_before(x, part, cutoff[part]) for x in (s, self.scenario))
            if mine != theirs:
                raise ScenarioError(
                    f"cannot fork '{s.name}' at t = {self.t:g} s: its {part} acts earlier than "
                    f"that or differs from '{self.scenario.name}''s, so its history differs"
                )
        child.take_state(self)
        j = child.sampler.names.index("controllability_det")  # a property of the child
        child.sampler.rows = [(*r[:j], child.controllability_det(r[0]), *r[j + 1 :])
                              for r in self.sampler.rows]  # fmt: skip
        child.sampler.states = {name: [np.zeros(width)] * len(child.sampler.rows)
                                for name, width in child.recorded.items()}  # fmt: skip
        child.wall_time = self.wall_time
        return child

    def take_state(self, other) -> None:
        """Continue from `other`'s fluid and body state at other.t (a copy): the fork's
        physics, and a restart with another time step (the fluid's variable-step AB2 takes
        the change) when other.t is a whole number of this run's steps."""
        steps = other.t / self.dt
        if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
            raise ScenarioError(f"cannot continue at t = {other.t:g} s: not a multiple of "
                                f"dt = {self.dt:g} s")  # fmt: skip
        self.fluid.restore({k: np.array(v, copy=True) for k, v in other.fluid.state().items()})
        self.q, self.values, self.forces = other.q.copy(), other.values, other.forces
        self.history_prev = None if other.history_prev is None else other.history_prev.copy()
        self.step_index = round(steps)

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        if str(arrays["identity"]) != self.identity():
            raise ScenarioError(
                "the checkpoint belongs to another scenario, grid or time step; "
                "run without --resume to start afresh"
            )
        self.step_index = int(arrays["step_index"])
        self.q = np.array(arrays["q"], dtype=float)
        self.z = np.array(arrays["z"], dtype=float)
        self.values = AxisValues(*map(float, arrays["values"]))
        fx, fy, m_a, cfl = map(float, arrays["forces"])
        self.forces = FluidForces(fx, fy, m_a, cfl)
        history = np.array(arrays["g_prev"], dtype=float)
        self.history_prev = history if history.size == 2 else None
        self.structure.restore_active(bool(arrays["controller_active"]))
        self.sampler.rows = [tuple(r) for r in arrays["samples"]]
        self.sampler.states = {name: [np.array(w) for w in arrays[name]] for name in self.recorded}
        self.wall_time = float(arrays["wall_time"])
        self.fluid.restore({k[6:]: v for k, v in arrays.items() if k.startswith("fluid/")})
        if self.controller is not None:
            self.controller.restore(
                {k[11:]: v for k, v in arrays.items() if k.startswith("controller/")}
            )


def _acting_before(s, part: str, t: float):
    """The scenario's controller or uncertainty if it switches on at or before t, else None."""
    c = getattr(s, part)
    if c is None or (part == "controller" and c.kind == "none") or c.start > t:
        return None
    return c

"""2D incompressible Navier-Stokes around a translating circular cylinder.

Finite volumes on a body-fitted polar O-grid (vivsim.fluid.navier_stokes.grid), staggered
u_r, u_theta, p. The mesh is fixed to the cylinder; the unknowns are the absolute (inertial-frame)
velocity and the true pressure, advected by the velocity relative to the mesh
(formulation (b), see vivsim.fluid.navier_stokes.convection). The far field therefore sees the
constant free stream, the wall the body velocity V(t), and the force integrated over the
wall is the inertial-frame force with no frame correction.

One step t_n -> t_n + dt (incremental pressure-correction projection, 2nd order):

1. explicit terms H = (w.grad)u - nu * (viscous coupling), Adams-Bashforth 2 in time;
2. predictor: (I - dt nu/2 L) u* = u^n + dt (-H_AB2 - grad p^(n-1/2)) + dt nu/2 L u^n,
   with the boundary values at t_n+1 (Crank-Nicolson; L the separable part of the
   vector Laplacian, solved directly by FFT in theta + tridiagonal in r);
3. projection: div grad phi = div u* / dt (same direct solver), u = u* - dt grad phi,
   p^(n+1/2) = p^(n-1/2) + phi.

Outer boundary: Dirichlet free stream where cos(theta) < 0 (upstream half), convective
outflow du/dt + U cos(theta) du/dr = 0 downstream, the outflow flux corrected so that the
net flux through the domain is zero (to round-off; the Poisson problem is pure Neumann).

Body coupling: `advance` imposes the wall velocity V^(n+1) = V^n + dt a^n (the motion the
time loop assumed). The step is affine in V^(n+1), so `FluidForces.added_mass` is its exact
discrete sensitivity -dF/da, the force of one step's response to a unit wall-velocity
change (potential-flow rho pi D^2/4 plus ~2 % impulsive viscous part on the default grid),
computed once per dt with the same direct solvers.

Flow actuation (navier_stokes.actuation): the wall moves at V plus a command times a
rotation's or the jets' pattern. Threads (navier_stokes.threads): bit-identical results
for any count, which is not among settings(): a checkpoint resumes with another.
"""

from __future__ import annotations

import math

import numpy as np

from vivsim.body.base import BodyMotion
from vivsim.common.errors import DivergenceError
from vivsim.common.kernel_cache import compile_once
from vivsim.fluid.base import FluidForces, FluidModelBase
from vivsim.fluid.navier_stokes.actuation import WallActuation
from vivsim.fluid.navier_stokes.boundary import flux_balance, rigid_velocity, step_boundary
from vivsim.fluid.navier_stokes.convection import max_cfl_rate, vorticity_centres
from vivsim.fluid.navier_stokes.forces import trig_table, wall_force_tabulated
from vivsim.fluid.navier_stokes.grid import PolarGrid
from vivsim.fluid.navier_stokes.initial import potential_start
from vivsim.fluid.navier_stokes.parameters import (
    CFL_LIMIT,
    CONVECTION_SCHEMES,
    DEFAULT_CFL,
    DEFAULT_GRID,
    MIN_GRID,
    developed_time_step,
    smallest_cell,
)
from vivsim.fluid.navier_stokes.poisson import (
    FourierTridiagonalSolver,
    crank_nicolson_solvers,
    poisson_coefficients,
)
from vivsim.fluid.navier_stokes.predictor import (
    laplacian_ur_coefficients,
    laplacian_ut_coefficients,
)
from vivsim.fluid.navier_stokes.probes import PressureProbes
from vivsim.fluid.navier_stokes.response import add_responses, unit_wall_fields, unit_wall_response
from vivsim.fluid.navier_stokes.step import projection_step, work_space
from vivsim.fluid.navier_stokes.threads import kernel_threads, usable_threads


class NavierStokes(FluidModelBase):
    """Polar-grid Navier-Stokes model of the fixed or moving cylinder (D = U = rho = 1)."""

    name = "navier-stokes"

    def __init__(self, reynolds: float, n_theta: int = DEFAULT_GRID["n_theta"],
                 n_r: int = DEFAULT_GRID["n_r"], r_outer: float = DEFAULT_GRID["r_outer"],
                 cfl: float = DEFAULT_CFL, convection: str = CONVECTION_SCHEMES[0],
                 wall_spacing: float | None = None, perturbation: float = 0.05,
                 freestream: float = 1.0, threads: int | None = None,
                 actuator_speed: float = 0.0):
        if not reynolds > 0:
            raise ValueError(f"reynolds must be > 0, got {reynolds}")
        if n_theta < MIN_GRID["n_theta"] or n_theta % 4 or n_r < MIN_GRID["n_r"]:
            raise ValueError(f"grid n_theta={n_theta}, n_r={n_r}: need n_theta >= "
                             f"{MIN_GRID['n_theta']} (a multiple of 4), n_r >= {MIN_GRID['n_r']}")
        if not r_outer >= MIN_GRID["r_outer"]:
            raise ValueError(f"r_outer must be >= {MIN_GRID['r_outer']}, got {r_outer}")
        if not 0 < cfl <= CFL_LIMIT:
            raise ValueError(f"cfl must be in (0, {CFL_LIMIT}], got {cfl}")
        if convection not in CONVECTION_SCHEMES:
            raise ValueError(f"convection must be one of {CONVECTION_SCHEMES}, got {convection!r}")
        compile_once("navier-stokes", compile_kernels)  # the kernels, once across processes
        #: threads of the step's kernels (navier_stokes.threads; None: by the grid's size)
        self.threads = usable_threads(threads, n_theta * n_r)
        self.reynolds, self.nu = float(reynolds), 1.0 / float(reynolds)
        self.cfl_target, self.convection = float(cfl), convection
        self.perturbation, self.freestream = float(perturbation), float(freestream)
        #: the largest wall speed a flow actuator gives (it raises the start's dt estimate)
        self.actuator_speed = float(actuator_speed)
        #: the flow actuator's wall (navier_stokes.actuation), None without one
        self.wall: WallActuation | None = None
        self.mesh = mesh = PolarGrid(n_theta, n_r, r_outer, wall_spacing)
        self._cos_c, self._sin_c = np.cos(mesh.theta_c), np.sin(mesh.theta_c)
        self._cos_f, self._sin_f = np.cos(mesh.theta_f), np.sin(mesh.theta_f)
        self._trig = (self._cos_c, self._sin_c, self._cos_f, self._sin_f)
        self._poisson = FourierTridiagonalSolver(*poisson_coefficients(mesh), n_theta,
                                                 singular=True)
        self._lap_r = laplacian_ur_coefficients(mesh)
        self._lap_t = laplacian_ut_coefficients(mesh)
        self._laplacians = self._lap_r + self._lap_t
        self._geometry = (mesh.r_f, mesh.r_c, mesh.r_m, mesh.dr, mesh.delta, mesh.dtheta)
        outflow = self._cos_c > 0.0  # the cells whose outer face lets flow out
        self._flux_constants = (mesh.r_f[0], mesh.r_f[-1], outflow, int(outflow.sum()))
        u = self.freestream  # outer_boundary's constants: outflow speed, inflow values
        self._outer_constants = (np.maximum(u * self._cos_c, 0.0), np.maximum(u * self._cos_f, 0.0),
                                 mesh.dr[-1], mesh.delta[-1], self._cos_c <= 0.0,
                                 self._cos_f <= 0.0, u * self._cos_c, -u * self._sin_f)
        self._force_trig = trig_table(mesh.theta_c) + trig_table(mesh.theta_f)
        self._implicit: dict[float, tuple] = {}  # dt -> _solver_arrays(dt)
        self._added_mass: dict[float, float] = {}
        self._work: tuple | None = None  # projection_step's work space, made at the first step
        self._init_fields()

    @classmethod
    def from_parameters(cls, p, flow) -> NavierStokes:
        """The model of a scenario's Navier-Stokes keys (NavierStokesParameters) and flow."""
        g = p.grid
        return cls(reynolds=flow.reynolds, n_theta=g.n_theta, n_r=g.n_r, r_outer=g.r_outer,
                   cfl=p.cfl, convection=p.convection, threads=p.threads,
                   actuator_speed=flow.actuator_speed)  # fmt: skip

    # ------------------------------------------------------------------ set-up
    def _init_fields(self) -> None:
        """The impulsive start (navier_stokes.initial): potential flow and a weak bound
        circulation that triggers the shedding; no history."""
        self.ur, self.ut, self.p, self.ut_outer = potential_start(self.mesh, self.freestream,
                                                                  self.perturbation)
        self.ut_wall = np.zeros(self.mesh.n_theta)
        self.hr_prev = np.zeros_like(self.ur)
        self.ht_prev = np.zeros_like(self.ut)
        self.dt_prev = 0.0  # 0: no previous step, the first step uses forward Euler
        self.step_count = 0
        self.last_dt = 0.0
        self.previous_viscous = np.array([math.nan, math.nan])  # viscous force at t_n
        self.assumed_wall_velocity = np.zeros(2)  # the wall velocity the last step took
        self.command = 0.0  # the flow actuator's command of the next step
        self._responses: dict[float, tuple] = {}

    def _solver_arrays(self, dt: float) -> tuple:
        """(lo, inv, cp) of the u_r and u_theta Crank-Nicolson operators I - dt nu/2 L
        (factored once per dt) and of the Poisson solver, as projection_step takes them."""
        if dt not in self._implicit:
            self._implicit[dt] = crank_nicolson_solvers(self._lap_r, self._lap_t, self._poisson,
                                                        0.5 * dt * self.nu, self.mesh.n_theta)
            if len(self._implicit) > 4:  # variable dt: keep the few most recent
                self._implicit.pop(next(iter(self._implicit)))
        return self._implicit[dt]

    # ------------------------------------------------------------------ protocol
    def stable_dt(self) -> float:
        """cfl_target / (CFL per unit dt): the larger of the current field's and the
        developed flow's estimate (navier_stokes.parameters.DEVELOPED_WALL_SPEED and
        DEFAULT_CFL say why), so a run keeps one dt from the start."""
        mesh = self.mesh
        developed = developed_time_step(smallest_cell(mesh), self.cfl_target, self.freestream,
                                        self.actuator_speed)
        if self.step_count == 0:  # the initial field is the artificial impulsive start
            return developed
        zero = np.zeros(mesh.n_theta)
        with kernel_threads(self.threads):
            rate = max_cfl_rate(self.ur, self.ut, zero, zero, mesh.dr, mesh.r_c, mesh.dtheta)
        return min(developed, self.cfl_target / max(rate, 1e-12))

    def set_time_step(self, dt: float) -> None:
        """Fix the run's dt: the viscous operators and the added mass, factored; settings'
        dt (checkpoint keys compare settings)."""
        self.last_dt = float(dt)
        self._solver_arrays(dt)
        self.added_mass(dt)

    def advance(self, t: float, dt: float, body: BodyMotion) -> FluidForces:
        """One step; returns the force at the step's midpoint t + dt/2 (FluidForces.time).

        The projection's pressure is p^(n+1/2), so the pressure force is a midpoint value;
        the viscous force is averaged over the step's ends to match. The wall velocity at
        t + dt is taken as V + dt a; once the structure has moved, `correct` puts the true
        one in (the step is affine in it), so the fluid never carries a wall-velocity error.
        """
        vx1, vy1 = body.vx + dt * body.ax, body.vy + dt * body.ay
        self.assumed_wall_velocity = np.array([vx1, vy1])
        if self.wall is None:
            mesh_velocity, wall_ur, wall_ut, outer_ur, outer_ut = step_boundary(
                self.ur, self.ut, self.ut_outer, (body.vx, body.vy), (vx1, vy1), dt,
                self._trig, self._outer_constants, self._flux_constants)
        else:
            mesh_velocity, wall_ur, wall_ut, outer_ur, outer_ut = self.wall.boundary(
                self.command, dt, body, vx1, vy1)
        with kernel_threads(self.threads):
            cfl = self._step(dt, mesh_velocity, wall_ur, wall_ut, outer_ur, outer_ut, None)
        fx, fy, sx, sy = self._force_parts(wall_ut)  # wall_ut: the wall's u_theta at t + dt
        mz = power = 0.0
        if self.wall is not None:
            (ax_, ay_, bx, by), mz, power = self.wall.loads(self.command, wall_ut)
            fx, fy, sx, sy = fx + ax_, fy + ay_, sx + bx, sy + by
        self._check(t + dt, cfl, fx + fy)
        sx0, sy0 = self.previous_viscous if math.isfinite(self.previous_viscous[0]) else (sx, sy)
        self.previous_viscous = np.array([sx, sy])
        fx, fy = fx - 0.5 * (sx - sx0), fy - 0.5 * (sy - sy0)
        return FluidForces(fx=fx, fy=fy, added_mass=self.added_mass(dt), cfl=cfl, time=0.5,
                           mz=mz, power=power)

    # ------------------------------------------------------------------ flow actuation
    def wall_angles(self) -> tuple[np.ndarray, np.ndarray, float]:
        return self.mesh.theta_c.copy(), self.mesh.theta_f.copy(), float(self.mesh.r_f[0])

    def set_wall_actuation(self, pattern) -> None:
        """A flow actuator's wall velocity per unit command, relative to the body's
        translation (vivsim.actuation.profiles): (normal at theta_c, tangential at theta_f)."""
        self.wall = WallActuation(self, pattern)

    def actuate(self, command: float) -> None:
        """The actuator's command for the next step: the wall moves at the rigid velocity
        plus command times the pattern at its end (held over the step)."""
        if self.wall is None:
            raise ValueError("no wall actuation set (set_wall_actuation)")
        self.command = float(command)

    def correct(self, body: BodyMotion) -> None:
        """Replace the assumed wall velocity of the last step by the body's true one.

        The step is affine in the wall velocity V^(n+1) (convection is explicit), so adding
        dV times the step's response to a unit wall velocity (precomputed per dt with the
        direct solvers) gives exactly the step taken with the true V^(n+1): the coupled
        fluid-structure step is then the monolithic one, stable at any mass ratio.
        """
        dvx, dvy = body.vx - self.assumed_wall_velocity[0], body.vy - self.assumed_wall_velocity[1]
        if dvx == 0.0 and dvy == 0.0:
            return
        rx, ry = self._unit_responses(self.last_dt)
        with kernel_threads(self.threads):
            for key in ("ur", "ut", "p", "ut_wall"):
                add_responses(getattr(self, key), dvx, rx[key], dvy, ry[key])
        self.ur[0] = rigid_velocity(body.vx, body.vy, *self._trig)[0]
        if self.wall is not None:
            self.ur[0] += self.command * self.wall.normal
        self.previous_viscous = self.previous_viscous + dvx * rx["viscous"] + dvy * ry["viscous"]
        self.assumed_wall_velocity = np.array([body.vx, body.vy])

    def state(self) -> dict[str, np.ndarray]:
        return {**{k: getattr(self, k).copy() for k in FIELDS},
                "scalars": np.array([self.dt_prev, self.step_count, self.last_dt]),
                "previous_viscous": self.previous_viscous.copy(),
                "assumed_wall_velocity": self.assumed_wall_velocity.copy(),
                "command": np.array(self.command)}

    def restore(self, state: dict[str, np.ndarray]) -> None:
        for key in FIELDS:
            if np.shape(state[key]) != getattr(self, key).shape:
                raise ValueError(f"checkpoint field {key} has shape {np.shape(state[key])}, "
                                 f"the grid needs {getattr(self, key).shape}")
            setattr(self, key, np.array(state[key], dtype=float))
        self.dt_prev, steps, self.last_dt = (float(v) for v in state["scalars"])
        self.step_count = int(steps)
        for key in ("previous_viscous", "assumed_wall_velocity"):
            setattr(self, key, np.array(state[key], dtype=float))
        self.command = float(state.get("command", 0.0))  # checkpoints before actuation: 0

    def fields(self) -> dict[str, np.ndarray]:
        """Vorticity and pressure (reference: the upstream far field) at cell centres."""
        mesh = self.mesh
        w = vorticity_centres(self.ur, self.ut, self.ut_wall, self.ut_outer, mesh.r_f, mesh.r_c,
                              mesh.delta, mesh.dtheta, np.empty_like(self.p))
        p_ref = self.p[-1, self._cos_c < 0].mean()
        return {"vorticity": w.T.copy(), "pressure": (self.p - p_ref).T.copy()}

    def pressure_probes(self, wall_angles, points) -> PressureProbes:
        """Probes of this grid (navier_stokes.probes); probes.read(model) reads them."""
        return PressureProbes(self.mesh, wall_angles, points)

    def grid(self) -> dict[str, np.ndarray]:
        return {"r": self.mesh.r_c.copy(), "theta": self.mesh.theta_c.copy()}

    def settings(self) -> dict[str, float | int | str]:
        mesh = self.mesh
        return {"fluid_model": self.name, "formulation": "absolute velocity, body-fixed mesh",
                "reynolds": self.reynolds, "n_theta": mesh.n_theta, "n_r": mesh.n_r,
                "r_outer": mesh.r_outer, "cells": mesh.cells, "wall_spacing": mesh.wall_spacing,
                "wall_aspect_ratio": mesh.aspect_ratio_wall(),
                "dt": self.last_dt or self.stable_dt(),
                "cfl_target": self.cfl_target, "cfl_limit": CFL_LIMIT,
                "convection": self.convection, "time_scheme": "AB2 / Crank-Nicolson projection",
                "perturbation": self.perturbation}

    # ------------------------------------------------------------------ the step
    def step_with_boundary(self, dt, vx, vy, wall_ur, wall_ut, outer_ur, outer_ut,
                           source=None) -> float:
        """Advance by dt with the boundary values at t + dt given; returns the step's CFL.

        (vx, vy): mesh (body) velocity at t_n, which advects; wall_ur/outer_ur at theta_c,
        wall_ut/outer_ut at theta_f. Flexible boundaries serve the annulus tests.
        source: None, or (s_r, s_t), a momentum source (acceleration) on the u_r faces
        (shape of ur; rows 0 and n_r unused) and the u_theta faces (shape of ut), added as
        dt * s to the predictor's explicit side. Give its value at the step's midpoint
        t + dt/2, where it is second order in time like the CN/AB2 terms (the manufactured
        solutions of tests/test_mms.py use it). None adds nothing.
        Runs on self.threads threads (numba's), restored afterwards.
        """
        wall_ur, wall_ut, outer_ut = (np.array(v, dtype=float)
                                      for v in (wall_ur, wall_ut, outer_ut))
        outer_ur = np.array(outer_ur, dtype=float)
        flux_balance(outer_ur, wall_ur, *self._flux_constants)
        with kernel_threads(self.threads):
            return self._step(dt, rigid_velocity(vx, vy, *self._trig), wall_ur, wall_ut,
                              outer_ur, outer_ut, source)

    def _step(self, dt, mesh_velocity, wall_ur, wall_ut, outer_ur, outer_ut, source) -> float:
        """The step with its boundary values (outer_ur flux-balanced); wall_ut and outer_ut
        become the model's (the caller's copies)."""
        c1, c2 = 1.0, 0.0  # first step: forward Euler
        if self.dt_prev > 0.0:  # variable-step Adams-Bashforth 2
            c2 = 0.5 * dt / self.dt_prev
            c1 = 1.0 + c2
        out = (np.empty_like(self.ur), np.empty_like(self.ut), np.empty_like(self.ur),
               np.empty_like(self.ut), np.empty_like(self.p))
        rate = projection_step(
            (self.ur, self.ut, self.p, self.hr_prev, self.ht_prev),
            (self.ut_wall, self.ut_outer, wall_ur, outer_ur, wall_ut, outer_ut), mesh_velocity,
            self._geometry, self._laplacians, self._solver_arrays(dt),
            (self.nu, c1, c2, dt, 0.5 * dt * self.nu), self.convection == "quick",
            self.threads,
            _NO_SOURCE if source is None else tuple(np.asarray(s, dtype=float) for s in source),
            self._work_space(), out)
        self.hr_prev, self.ht_prev, self.ur, self.ut, self.p = out
        self.ut_wall, self.ut_outer = wall_ut, outer_ut
        self.dt_prev = dt
        self.step_count += 1
        self.last_dt = dt
        return dt * rate

    def _work_space(self) -> tuple:
        """projection_step's arrays, made once (a unit-response probe may share them)."""
        if self._work is None:
            self._work = work_space(self.ur, self.ut)
        return self._work

    def _check(self, t: float, cfl: float, force: float) -> None:
        """Stop at a non-finite field or a CFL above the limit. The force stands for the
        fields: a NaN or Inf anywhere reaches every cell in the step that makes it (the
        direct solves' FFTs couple a row, their sweeps all rows), the wall included."""
        finite = math.isfinite(force)
        if not finite or cfl > CFL_LIMIT:
            what = "non-finite velocity/pressure" if not finite else f"CFL {cfl:.3g} > {CFL_LIMIT}"
            raise DivergenceError(f"Navier-Stokes diverged at t = {t:.6g} s, step "
                                  f"{self.step_count}: {what} (CFL {cfl:.3g})",
                                  t=t, step=self.step_count, cfl=cfl)

    # ------------------------------------------------------------------ forces
    def force_parts(self, vx: float, vy: float):
        """(fx, fy, fx_viscous, fy_viscous) with the wall moving rigidly at (vx, vy)."""
        return self._force_parts(rigid_velocity(vx, vy, *self._trig)[2])

    def _force_parts(self, vt_f):
        """force_parts with the wall's u_theta (at theta_f) given."""
        mesh = self.mesh
        px, py, sx, sy = wall_force_tabulated(self.p, self.ut, vt_f, mesh.r_c, mesh.r_f[0],
                                              self._force_trig, mesh.dtheta, self.nu)
        return px + sx, py + sy, sx, sy

    def _unit_responses(self, dt: float) -> tuple[dict, dict]:
        """Fields of one step from rest to a unit wall velocity in x and in y (cached)."""
        if dt not in self._responses:
            self._responses[dt] = tuple(unit_wall_fields(self, dt, axis) for axis in (0, 1))
            if len(self._responses) > 2:
                self._responses.pop(next(iter(self._responses)))
        return self._responses[dt]

    def added_mass(self, dt: float) -> float:
        """Exact discrete -dF_x/da_x of one step (kg/m), a = (V^(n+1) - V^n) / dt
        (navier_stokes.response.unit_wall_response; the same in y, no cross terms)."""
        if dt not in self._added_mass:
            self._added_mass[dt] = unit_wall_response(self, dt)
        return self._added_mass[dt]


_NO_SOURCE = (np.zeros((0, 0)), np.zeros((0, 0)))  # the source arrays' type where none is given
#: the prognostic fields of a checkpoint
FIELDS = ("ur", "ut", "p", "ut_wall", "ut_outer", "hr_prev", "ht_prev")


def compile_kernels() -> None:
    """One step of a tiny grid: compiles every kernel of the step for the argument types of
    any grid (NavierStokes calls it, through compile_once, before its first step)."""
    model = NavierStokes(reynolds=100.0, n_theta=2 * MIN_GRID["n_theta"],
                         n_r=2 * MIN_GRID["n_r"], r_outer=10.0)  # fmt: skip
    model.set_time_step(model.stable_dt())
    model.advance(0.0, model.stable_dt(), BodyMotion())

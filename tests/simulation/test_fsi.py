"""Fluid-structure coupling with the Navier-Stokes solver on small grids (issue 4):
free decay in fluid at rest against Stokes-Wang, time-step convergence of the coupled
system, the energy balance, and stability at low mass ratio."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vivsim.common.units import DISPLACED_MASS
from vivsim.fluid.navier_stokes.model import NavierStokes
from vivsim.post.metrics import dominant_frequency
from vivsim.scenario import load_text
from vivsim.simulation.loop import Simulation

pytestmark = pytest.mark.validation

RE = 150.0
SMALL = "{n_theta: 64, n_r: 48, r_outer: 12}"


def scenario(structure: str, end: float, dt: float, sample: float, grid: str = SMALL):
    return load_text(f"""\
name: fsi
flow: {{reynolds: {RE}}}
fluid: {{model: navier-stokes, grid: {grid}, dt: {dt}}}
structure: {structure}
time: {{end: {end}, sample_every: {sample}}}
output: {{fields_every: 0, checkpoint_every: 0}}
""")


def stokes_wang(f: float) -> tuple[float, float]:
    """Added-mass coefficient and linear damping (kg/(m s)) of a cylinder oscillating with
    small amplitude at frequency f in fluid at rest (Stokes 1851; Wang 1968, J. Fluid Mech.
    32): C_m = 1 + 4 (pi beta)^(-1/2) + (pi beta)^(-3/2), beta = D^2 f / nu; the drag's
    first harmonic is a damping 4 rho V omega [(pi beta)^(-1/2) + (pi beta)^(-1)
    - (pi beta)^(-3/2) / 4] with rho V the displaced mass."""
    x = math.pi * f * RE  # pi beta, D = 1, nu = 1/Re
    cm = 1 + 4 * x**-0.5 + x**-1.5
    damping = 4 * DISPLACED_MASS * 2 * math.pi * f * (x**-0.5 + 1 / x - 0.25 * x**-1.5)
    return cm, damping


def test_free_decay_in_fluid_at_rest_matches_stokes_wang():
    mass, f_n, y0 = 2.0 * DISPLACED_MASS, 0.3, 0.02
    k = mass * (2 * math.pi * f_n) ** 2
    loaded = scenario(f"{{dof: [y], mass: {mass}, stiffness: {k}, initial: {{y: {y0}}}}}",
                      end=12.0, dt=0.01, sample=0.02,
                      grid="{n_theta: 96, n_r: 72, r_outer: 12}")
    fluid = NavierStokes(RE, n_theta=96, n_r=72, r_outer=12.0, freestream=0.0, perturbation=0.0)
    sim = Simulation(loaded, fluid=fluid)
    sim.run()
    ts = sim.timeseries()
    f = f_n
    for _ in range(20):  # C_m depends on the frequency it sets
        cm, c = stokes_wang(f)
        f = f_n * math.sqrt(mass / (mass + cm * DISPLACED_MASS))
    measured_f = dominant_frequency(ts["t"], ts["y"])
    assert measured_f == pytest.approx(f, rel=0.03)
    # decay rate from successive peaks of y: envelope exp(-c t / (2 (m + m_a)))
    y, t = ts["y"], ts["t"]
    peaks = [i for i in range(1, len(y) - 1) if y[i] > y[i - 1] and y[i] >= y[i + 1] and y[i] > 0]
    rate = -np.polyfit(t[peaks], np.log(y[peaks]), 1)[0]
    expected = c / (2 * (mass + cm * DISPLACED_MASS))
    assert rate == pytest.approx(expected, rel=0.15)


FLOW_CASE = "{dof: [x, y], mass_ratio: 2.0, reduced_velocity: 5.0, initial: {y: 0.1}}"


def _y_from(start_state: Simulation, t0: float, end: float, dt: float) -> np.ndarray:
    """y(t) on [t0, end] from the fine run's state at t0, with time step dt (the solver's
    AB2 takes the step change; an impulsive start would be singular and mask the order)."""
    sim = Simulation(scenario(FLOW_CASE, end=end, dt=dt, sample=0.04))
    sim.take_state(start_state)
    assert sim.t == pytest.approx(t0)
    ys = []
    every = round(sim.sample_every / dt)  # the study's dt divide the sampling interval
    while sim.step_index < sim.n_steps:
        sim.step()
        if sim.step_index % every == 0:
            ys.append(sim.state.y)
    return np.array(ys)


def test_coupled_time_step_convergence():
    """y(t) over 4 s in developing flow, restarted from one state: order >= 1.8 in dt."""
    start = Simulation(scenario(FLOW_CASE, end=4.0, dt=0.005, sample=0.04))
    start.run()
    y1, y2, y3 = (_y_from(start, 4.0, 8.0, dt) for dt in (0.02, 0.01, 0.005))
    order = math.log2(np.max(np.abs(y1 - y2)) / np.max(np.abs(y2 - y3)))
    assert order >= 1.8, order


def test_energy_exchanged_with_the_fluid_balances_the_structure():
    """No damping, no control: E(t) - E(0) = integral of F . v dt (trapezoid over steps)."""
    loaded = scenario("{dof: [x, y], mass_ratio: 2.0, reduced_velocity: 5.0, "
                      "initial: {y: 0.1}}", end=10.0, dt=0.01, sample=0.02)
    sim = Simulation(loaded)
    m, k = sim.derived.mass, sim.derived.stiffness_y

    def energy():
        x, y, vx, vy = sim.state.body
        return 0.5 * m * (vx**2 + vy**2) + 0.5 * k * (x**2 + y**2)

    e0, work = energy(), 0.0
    sim.run(end=sim.dt)  # the impulsive first step holds its force: start after it
    e1 = energy()
    p_prev = sim.state.forces.fx * sim.state.vx + sim.state.forces.fy * sim.state.vy
    while sim.step_index < sim.n_steps:
        sim.step()
        p = sim.state.forces.fx * sim.state.vx + sim.state.forces.fy * sim.state.vy
        work += 0.5 * sim.dt * (p + p_prev)
        p_prev = p
    change = energy() - e1
    assert abs(change - work) < 0.01 * max(abs(work), abs(change - (e1 - e0))), (change, work)


@pytest.mark.parametrize("mass_ratio", [1.0, 0.5, 0.1])
def test_stable_at_low_mass_ratio(mass_ratio):
    """Implicit added mass plus the exact wall-velocity correction keep the staggered loop
    stable at m* = 1, 0.5 and 0.1 (Ca/m* = 1, 2, 10; explicit exchange fails near 1)."""
    loaded = scenario(f"{{dof: [x, y], mass_ratio: {mass_ratio}, reduced_velocity: 5.0, "
                      "initial: {y: 0.1}}", end=20.0, dt=0.02, sample=0.04)
    sim = Simulation(loaded)
    sim.run()
    y = sim.timeseries()["y"]
    assert np.all(np.isfinite(y)) and np.max(np.abs(y)) < 1.5


def test_wall_velocity_correction_is_exact():
    """A step taken with an assumed wall velocity and then corrected equals the step taken
    with the true one (the step is affine in the wall velocity)."""
    from vivsim.body.base import BodyMotion

    a = NavierStokes(RE, n_theta=48, n_r=32, r_outer=10.0)
    b = NavierStokes(RE, n_theta=48, n_r=32, r_outer=10.0)
    dt = 0.01
    for k in range(20):  # develop a little, moving
        body = BodyMotion(vx=0.01 * k, vy=0.02, ax=0.1, ay=0.0)
        for m in (a, b):
            m.advance(k * dt, dt, body)
            m.correct(BodyMotion(vx=0.01 * k + 0.001, vy=0.02))
    true = BodyMotion(vx=0.3, vy=-0.1)
    a.advance(0.2, dt, BodyMotion(vx=0.2, vy=0.05, ax=1.0, ay=-2.0))  # assumes V + dt a
    a.correct(true)
    b.advance(0.2, dt, BodyMotion(vx=0.2, vy=0.05, ax=(0.3 - 0.2) / dt, ay=(-0.1 - 0.05) / dt))
    for key in ("ur", "ut", "p", "ut_wall"):
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), rtol=0, atol=1e-12)

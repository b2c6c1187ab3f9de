"""Method of manufactured solutions for the complete Navier-Stokes step on the polar grid.

A smooth, divergence-free velocity from a streamfunction with theta-dependence (modes
k = 0, 1, 2) and a pressure with theta-dependence are imposed on the annulus 0.5 <= r <= 1;
the momentum source that makes them an exact solution,

    S = du/dt + ((u - V).grad) u + grad p - nu (vector Laplacian of u),

is derived symbolically (sympy) and passed to NavierStokes.step_with_boundary(source=...)
at each step's midpoint. So every term of the step is exercised: radial and theta
convection (QUICK or central), the curvature terms u_th^2/r and u_r u_th/r, the explicit
viscous coupling -(2/r^2) du_th/dth and +(2/r^2) du_r/dth, the implicit viscous operators,
the pressure gradient, the projection, the mesh-relative advection (the mesh translates at
a constant V) and the Dirichlet boundary values at both radii (at t_n+1).

Norms of the velocity error (both components, interior unknowns: u_r on the interior radial
faces, u_th on all angular faces): max |e| and the area-weighted L2 norm
sqrt(sum(e^2 A) / sum(A)) with A the control-volume areas. `pytest -s` prints the errors
and the observed orders.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp  # noqa: E402 - a dev dependency (make test installs it); never skipped

from vivsim.fluid.navier_stokes.model import NavierStokes

pytestmark = pytest.mark.verification

R1, R2 = 0.5, 1.0  # the annulus: the cylinder wall and an outer wall at r_outer = 1
REYNOLDS = 10.0  # convection and viscosity both matter (U ~ 1, gap 0.5: cell Pe ~ 5 h)
MESH_VELOCITY = (0.3, -0.2)  # constant translation of the mesh (formulation (b))
#: grids of the spatial study: n_theta and n_r doubled together (log-polar, aspect 0.44)
GRIDS = ((64, 16), (128, 32), (256, 64))
ORDER = 1.8  # asserted; the scheme is nominally second order in space and time


@functools.cache
def manufactured(unsteady: bool):
    """Lambdified u_r, u_th, p and the source (s_r, s_th), each a function of (r, th, t)."""
    r, th, t = sp.symbols("r theta t", positive=True)
    nu = 1 / sp.Float(REYNOLDS)
    amp = 1 + sp.sin(2 * t) / 2 if unsteady else sp.Integer(1)
    psi = r**2 / 2 + amp * (sp.sin(2 * sp.pi * r) * sp.cos(2 * th) / 4 + r**3 * sp.sin(th) / 2)
    ur, ut = sp.diff(psi, th) / r, -sp.diff(psi, r)  # div u = 0 exactly
    p = amp * (sp.sin(3 * r) * sp.cos(th) + r**2 * sp.sin(2 * th) / 2)
    vx, vy = (sp.Float(v) for v in MESH_VELOCITY)
    wr = ur - (vx * sp.cos(th) + vy * sp.sin(th))  # velocity relative to the mesh
    wt = ut - (-vx * sp.sin(th) + vy * sp.cos(th))

    def lap(f):
        return sp.diff(r * sp.diff(f, r), r) / r + sp.diff(f, th, 2) / r**2

    s_r = (sp.diff(ur, t) + wr * sp.diff(ur, r) + wt / r * (sp.diff(ur, th) - ut)
           + sp.diff(p, r) - nu * (lap(ur) - ur / r**2 - 2 / r**2 * sp.diff(ut, th)))
    s_t = (sp.diff(ut, t) + wr * sp.diff(ut, r) + wt / r * (sp.diff(ut, th) + ur)
           + sp.diff(p, th) / r - nu * (lap(ut) - ut / r**2 + 2 / r**2 * sp.diff(ur, th)))
    return tuple(sp.lambdify((r, th, t), e, "numpy") for e in (ur, ut, p, s_r, s_t))


def sample(f, r, th, t):
    """f on the broadcast (r, th) points as a float array (constants broadcast too)."""
    shape = np.broadcast_shapes(np.shape(r), np.shape(th))
    return np.array(np.broadcast_to(f(r, th, t), shape), dtype=float)


def solve(n_theta, n_r, dt, t_end, unsteady, convection="quick"):
    """March from the exact solution at t = 0 to t_end; returns (model, exact fields at
    t_end, change of the velocity over the last step)."""
    ur_e, ut_e, p_e, sr_e, st_e = manufactured(unsteady)
    m = NavierStokes(REYNOLDS, n_theta=n_theta, n_r=n_r, r_outer=R2, convection=convection,
                     perturbation=0.0, freestream=0.0)
    g = m.mesh
    rf, rc = g.r_f[:, None], g.r_c[:, None]
    tc, tf = g.theta_c[None, :], g.theta_f[None, :]
    m.ur, m.ut = sample(ur_e, rf, tc, 0.0), sample(ut_e, rc, tf, 0.0)
    m.p = sample(p_e, rc, tc, -0.5 * dt)  # the step uses p^(n-1/2)
    m.ut_wall, m.ut_outer = sample(ut_e, R1, g.theta_f, 0.0), sample(ut_e, R2, g.theta_f, 0.0)
    source = (sample(sr_e, rf, tc, 0.0), sample(st_e, rc, tf, 0.0))  # steady: once
    steps = round(t_end / dt)
    change = math.nan
    for k in range(steps):
        t_new = (k + 1) * dt
        if unsteady:
            t_mid = (k + 0.5) * dt
            source = (sample(sr_e, rf, tc, t_mid), sample(st_e, rc, tf, t_mid))
        before = m.ur.copy()
        m.step_with_boundary(dt, *MESH_VELOCITY,
                             sample(ur_e, R1, g.theta_c, t_new), sample(ut_e, R1, g.theta_f, t_new),
                             sample(ur_e, R2, g.theta_c, t_new), sample(ut_e, R2, g.theta_f, t_new),
                             source=source)  # fmt: skip
        change = np.abs(m.ur - before).max()
    t = steps * dt
    exact = {"ur": sample(ur_e, rf, tc, t), "ut": sample(ut_e, rc, tf, t),
             "p": sample(p_e, rc, tc, t - 0.5 * dt)}  # fmt: skip
    return m, exact, change


def velocity_errors(m, exact) -> tuple[float, float]:
    """(max, area-weighted L2) of the velocity error over the interior unknowns."""
    g = m.mesh
    er, et = m.ur[1:-1] - exact["ur"][1:-1], m.ut - exact["ut"]
    area_r = np.broadcast_to((g.r_m[1:-1] * g.delta[1:-1])[:, None], er.shape)
    area_t = np.broadcast_to((g.r_c * g.dr)[:, None], et.shape)
    l2 = math.sqrt(((er**2 * area_r).sum() + (et**2 * area_t).sum())
                   / (area_r.sum() + area_t.sum()))  # fmt: skip
    return max(np.abs(er).max(), np.abs(et).max()), l2


def pressure_errors(m, exact) -> tuple[float, float]:
    """(max, area-weighted L2) of the pressure error p^(n+1/2), its mean removed."""
    e = m.p - exact["p"]
    area = np.broadcast_to((m.mesh.r_c * m.mesh.dr)[:, None], e.shape)
    e = e - (e * area).sum() / area.sum()
    return np.abs(e).max(), math.sqrt((e**2 * area).sum() / area.sum())


def cfl_dt(n_theta: int) -> float:
    """dt of CFL ~0.5 on the wall cells (peak speed ~3, r dtheta = pi / n_theta)."""
    return 0.64 / n_theta


def orders(errors) -> np.ndarray:
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


@pytest.mark.slow
@pytest.mark.parametrize("convection", ["quick", "central"])
def test_steady_manufactured_solution_converges_at_second_order_in_space(convection):
    """Steady solution: marched from the exact field to the discrete steady state (t = 3,
    the last step changes u by < 1e-9), whose error is purely spatial (the steady state of
    AB2/CN + incremental projection does not depend on dt)."""
    errors, p_errors = [], []
    for n_theta, n_r in GRIDS:
        m, exact, change = solve(n_theta, n_r, cfl_dt(n_theta), 3.0, False, convection)
        assert change < 1e-9, f"not steady on {n_theta} x {n_r}: last change {change:.2e}"
        errors.append(velocity_errors(m, exact))
        p_errors.append(pressure_errors(m, exact))
    p, p_p = orders(errors), orders(p_errors)
    print(f"\nMMS steady, {convection}, grids {GRIDS}: velocity errors (max, L2) "
          f"{np.array(errors).tolist()}, orders {p.tolist()}; pressure orders {p_p.tolist()}")
    assert p.min() >= ORDER, f"velocity orders (max, L2) {p}, errors {errors}"
    assert p_p.min() >= ORDER, f"pressure orders (max, L2) {p_p}, errors {p_errors}"

@pytest.mark.slow

def test_unsteady_manufactured_solution_converges_at_second_order_in_space_and_time():
    """Time-dependent amplitude 1 + sin(2t)/2 of the non-trivial part (velocity, pressure and
    the boundary values all change), t = 1, dt proportional to h (fixed CFL): the error is
    O(h^2 + dt^2) = O(h^2); its temporal part is ~0.2 % of it (test below)."""
    errors, p_errors = [], []
    for n_theta, n_r in GRIDS:
        m, exact, _ = solve(n_theta, n_r, cfl_dt(n_theta), 1.0, True)
        errors.append(velocity_errors(m, exact))
        p_errors.append(pressure_errors(m, exact))
    p, p_p = orders(errors), orders(p_errors)
    print(f"\nMMS unsteady, quick, grids {GRIDS}, dt = 0.64/n_theta: velocity errors (max, "
          f"L2) {np.array(errors).tolist()}, orders {p.tolist()}; pressure orders {p_p.tolist()}")
    assert p.min() >= ORDER, f"velocity orders (max, L2) {p}, errors {errors}"
    assert p_p.min() >= ORDER, f"pressure orders (max, L2) {p_p}, errors {p_errors}"


def test_unsteady_manufactured_solution_converges_at_second_order_in_time():
    """Fixed grid 32 x 8, t = 1, dt = 0.02 / 2^k, k = 0..3: self-convergence, so that the
    (much larger) spatial error cancels exactly: e_k = max |u(dt_k) - u(dt_k+1)| over the
    velocity unknowns, observed order log2(e_k / e_k+1). The first step is forward Euler
    (AB2 needs a previous step): one O(dt^2) local error, which keeps the global order 2."""
    fields, exact_errors = [], []
    for k in range(4):
        m, exact, _ = solve(32, 8, 0.02 / 2**k, 1.0, True)
        fields.append(np.concatenate([m.ur[1:-1].ravel(), m.ut.ravel()]))
        exact_errors.append(float(velocity_errors(m, exact)[0]))
    diffs = [float(np.abs(a - b).max()) for a, b in zip(fields[:-1], fields[1:])]
    p = orders(diffs)
    print(f"\nMMS temporal, 32 x 8, dt = 0.02, 0.01, 0.005, 0.0025: differences (max) {diffs}, "
          f"orders {p.tolist()}; error against the exact solution (spatial) {exact_errors}")
    assert p.min() >= ORDER, f"orders {p}, differences {diffs}"
    assert diffs[0] < 0.01 * exact_errors[0]  # temporal error << spatial at this CFL

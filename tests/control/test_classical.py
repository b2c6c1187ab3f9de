"""Classical baselines (issue 16): PID and LQR poles where designed, suppression on the wake
oscillator, anti-windup, and checkpoint/resume equality."""

import numpy as np
import pytest

from vivsim.control.base import PAPER_PLANT, NominalPlant
from vivsim.control.classical import (
    lqr_gain,
    lqr_matrices,
    pid_characteristic,
    pid_design,
    pid_design_poles,
)
from vivsim.control.parameters import ControllerParameters
from vivsim.control.registry import build
from vivsim.scenario import load, with_overrides
from vivsim.simulation.loop import Simulation

#: its module fixture is built once: every test of the module runs on one worker
pytestmark = pytest.mark.xdist_group("test_classical")

PLANTS = [PAPER_PLANT, NominalPlant(mass=7.0, stiffness=40.0, damping=0.3)]


def _controller(kind, plant, **keys):
    return build(ControllerParameters(kind=kind, start=0.0, **keys), plant)


def _closed_loop_matrix(c, plant, lag: float = 0.0):
    """d/dx of [y', y'', z'] at rest, x = [y, y', z], by central differences of the
    controller's own evaluate (so the implementation, not a formula, is tested); with
    lag > 0, of the plant behind a first-order actuator lag, x = [y, y', f_a, z] with
    f_a' = (u - f_a) / lag."""
    lagged = int(lag > 0)
    n = 2 + lagged + c.n_states
    jac = np.zeros((n, n))
    for j in range(n):
        cols = []
        for h in (1e-6, -1e-6):
            x = np.zeros(n)
            x[j] = h
            out = c.evaluate(0.0, x[0], x[1], 0.0, x[2 + lagged:])
            if lagged:
                ay = plant.f(x[0], x[1], 0.0) + plant.b * x[2]
                cols.append(np.concatenate([[x[1], ay, (out.u - x[2]) / lag], out.dz]))
            else:
                ay = plant.f(x[0], x[1], 0.0) + plant.b * out.u
                cols.append(np.concatenate([[x[1], ay], out.dz]))
        jac[:, j] = (cols[0] - cols[1]) / 2e-6
    return jac


@pytest.mark.parametrize("plant", PLANTS, ids=["paper", "heavy-damped"])
def test_pid_closed_loop_poles_are_the_design(plant):
    c = _controller("pid", plant)
    design = np.sort_complex(pid_design_poles(plant))
    poles = np.sort_complex(np.linalg.eigvals(_closed_loop_matrix(c, plant)))
    np.testing.assert_allclose(poles, design, rtol=1e-6)
    g = pid_design(plant)
    roots = np.roots(pid_characteristic(plant, g["kp"], g["ki"], g["kd"], g["derivative_filter"]))
    np.testing.assert_allclose(np.sort_complex(roots), design, rtol=1e-9)
    # the design is the same in units of omega_n for any plant
    paper = np.sort_complex(pid_design_poles(PAPER_PLANT))
    np.testing.assert_allclose(design / plant.omega_n, paper / PAPER_PLANT.omega_n)


def test_pid_gains_given_in_the_scenario_override_the_design():
    c = _controller("pid", PAPER_PLANT, pid={"kp": 5.0, "kd": 2.0})
    d = pid_design(PAPER_PLANT)
    assert (c.kp, c.kd, c.ki, c.derivative_filter) == (5.0, 2.0, d["ki"], d["derivative_filter"])


@pytest.mark.parametrize("plant", PLANTS, ids=["paper", "heavy-damped"])
def test_lqr_closed_loop_poles_are_scipys_and_the_hamiltonians(plant):
    c = _controller("lqr", plant)
    a, b, q, r = lqr_matrices(plant, 1.0, 0.1, 0.01)
    np.testing.assert_allclose(c.gain, lqr_gain(plant)[0])
    poles = np.sort_complex(np.linalg.eigvals(_closed_loop_matrix(c, plant)))
    np.testing.assert_allclose(poles, np.sort_complex(np.linalg.eigvals(a - b @ c.gain[None, :])),
                               rtol=1e-6)
    # independent of the Riccati solver: the stable eigenvalues of the Hamiltonian
    ham = np.block([[a, -b @ np.linalg.solve(r, b.T)], [-q, -a.T]])
    stable = np.sort_complex([e for e in np.linalg.eigvals(ham) if e.real < 0])
    np.testing.assert_allclose(poles, stable, rtol=1e-6)
    # plant-scaled weights: |s| = (1 + q_y / r)^(1/4) omega_n for an undamped plant
    if plant.damping == 0:
        np.testing.assert_allclose(np.abs(poles), 101 ** 0.25 * plant.omega_n, rtol=1e-9)


@pytest.mark.parametrize("plant", PLANTS, ids=["paper", "heavy-damped"])
def test_lqr_with_a_vanishing_lag_is_the_instantaneous_design(plant):
    k = lqr_gain(plant, lag=1e-6)[0]
    # f_a follows u: u (1 + K_a) = -K [y, y'], the instantaneous design's law
    np.testing.assert_allclose(k[:2] / (1 + k[2]), lqr_gain(plant)[0], rtol=1e-4)


@pytest.mark.parametrize("lag", [0.3, 1.0, 3.0])
def test_lqr_designed_for_the_actuators_lag_stabilises_the_lagged_plant(lag):
    """Behind a lag of the order of the shedding period the lag-blind design loses its
    margin (unstable from about lag 1 s on the paper's plant); the design that models
    the lag keeps every pole in the left half plane and decays faster."""
    aware = _controller("lqr", PAPER_PLANT, lqr={"lag": lag})
    blind = _controller("lqr", PAPER_PLANT)
    slowest = {name: max(np.linalg.eigvals(_closed_loop_matrix(c, PAPER_PLANT, lag)).real)
               for name, c in (("aware", aware), ("blind", blind))}  # fmt: skip
    assert slowest["aware"] < 0
    assert slowest["aware"] < slowest["blind"]
    # the model's own poles: those of the augmented design, and its estimate's -1/lag
    a, b, _, _ = lqr_matrices(PAPER_PLANT, 1.0, 0.1, 0.01, lag)
    k = np.r_[aware.gain, aware.lag_gain]
    design = np.linalg.eigvals(a - b @ k[None, :])
    poles = np.linalg.eigvals(_closed_loop_matrix(aware, PAPER_PLANT, lag))
    np.testing.assert_allclose(np.sort_complex(poles),
                               np.sort_complex(np.r_[design, -1.0 / lag]), rtol=1e-5, atol=1e-6)


def test_lqr_lift_cancellation_is_affine_with_slope_minus_one():
    c = _controller("lqr", PAPER_PLANT, lqr={"cancel_lift": True})
    u0, u1 = (c.evaluate(0.0, 0.1, 0.2, f, np.zeros(0)) for f in (0.0, 0.5))
    assert u1.u - u0.u == pytest.approx(-0.5) and u0.du_dlift == -1.0
    assert _controller("lqr", PAPER_PLANT).evaluate(0.0, 0.1, 0.2, 0.5, np.zeros(0)).du_dlift == 0.0
    sat = _controller("lqr", PAPER_PLANT, lqr={"cancel_lift": True}, max_force=0.01)
    out = sat.evaluate(0.0, 0.1, 0.2, 0.5, np.zeros(0))
    assert out.u == -0.01 and out.du_dlift == 0.0


def test_pid_anti_windup_back_calculates_while_saturated():
    c = _controller("pid", PAPER_PLANT, max_force=0.5)
    free = _controller("pid", PAPER_PLANT)
    z = np.array([0.0, 0.0])
    out, raw = c.evaluate(0.0, 0.2, 0.0, 0.0, z), free.evaluate(0.0, 0.2, 0.0, 0.0, z)
    assert out.u == -0.5 and raw.u < -0.5
    assert raw.dz[0] == pytest.approx(0.2)  # unsaturated: I' = e
    expected = 0.2 - (out.u - raw.u) / (c.ki * c.tracking_time)
    assert out.dz[0] == pytest.approx(expected) and out.dz[0] < 0.2


# -- on the wake oscillator ----------------------------------------------------------------
WAKE = {"time.end": 125.0, "output.checkpoint_every": 0.0}


@pytest.fixture(scope="module")
def free_state():
    base = with_overrides(load("scenarios/wake/wake-smc.yaml"), **WAKE)
    parent = Simulation(with_overrides(base, **{"controller.kind": "none"}))
    parent.run(end=100.0)
    return base, parent


@pytest.mark.parametrize("keys", [
    {"controller.kind": "pid"},
    {"controller.kind": "pid", "controller.max_force": 1.5},
    {"controller.kind": "lqr"},
    {"controller.kind": "lqr", "controller.lqr": {"cancel_lift": True}},
], ids=["pid", "pid-saturated", "lqr", "lqr-cancel-lift"])  # fmt: skip
def test_classical_controllers_suppress_the_wake_oscillator_vibration(free_state, keys):
    base, parent = free_state
    ts = parent.timeseries()
    free = np.max(np.abs(ts["y"][ts["t"] > 60.0]))
    assert free > 0.5  # the saturated free vibration of the calibrated plant, y/D ~ 0.64
    sim = parent.fork(with_overrides(base, **keys))
    sim.run()
    ts = sim.timeseries()
    late = np.max(np.abs(ts["y"][ts["t"] >= 120.0]))
    assert late < 0.03 * free, late
    if "controller.max_force" in keys:
        assert np.max(np.abs(ts["u"])) <= 1.5


def test_pid_run_resumes_from_a_checkpoint_bit_for_bit():
    sc = with_overrides(load("scenarios/wake/wake-smc.yaml"), **{
        "controller.kind": "pid", "controller.start": 10.0, "controller.sensor_noise": 1e-3,
        "controller.max_force": 1.0, "time.end": 30.0, "output.checkpoint_every": 0.0})  # fmt: skip
    straight = Simulation(sc)
    straight.run()
    first = Simulation(sc)
    first.run(end=20.0)
    arrays = {k: np.array(v, copy=True) for k, v in first.checkpoint_arrays().items()}
    resumed = Simulation(sc)
    resumed.restore(arrays)
    resumed.run()
    a, b = straight.timeseries(), resumed.timeseries()
    assert np.max(np.abs(a["u"])) > 0
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    np.testing.assert_array_equal(straight.state.z, resumed.state.z)

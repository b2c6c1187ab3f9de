"""Controller building blocks: registry, sliding surface, control law, RBF net, uncertainty,
controllability."""

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from plant import OMEGA_N, PAPER_PLANT, make, simulate

from vivsim.control.base import Controller, NominalPlant, controllability_determinant
from vivsim.control.controllability import (
    controllability_det,
    controllability_matrix,
    is_controllable,
)
from vivsim.control.parameters import CONTROLLER_KINDS
from vivsim.control.rbf import RBFNetwork, fill_distance, plant_scales
from vivsim.control.registry import entries
from vivsim.control.sliding_parameters import DEFAULT_GAINS
from vivsim.control.smc import SlidingModeController, sliding_surface, soft_reference
from vivsim.control.uncertainty import Uncertainty

B = 1.0 / 1.571


def _make(kind, **kw):
    kw.setdefault("variant", "paper")
    return make(kind, **kw)


# -- registry ------------------------------------------------------------------------------
def test_registry_kinds_and_defaults():
    """The defaults are the paper's table (vivsim/data/reference.yaml, paper.gains); k_SE
    is the variant's (None), which is the paper's 0.01 in the paper variant."""
    from vivsim.common.reference import load_reference
    from vivsim.control.smc import resolve_gains

    paper = load_reference()["paper"]
    assert set(CONTROLLER_KINDS) == {"none", *entries()}
    assert DEFAULT_GAINS["k_SE"] is None
    assert resolve_gains({}) == paper["gains"]
    assert (PAPER_PLANT.mass, PAPER_PLANT.stiffness) == tuple(paper["plant"].values())
    assert _make("none") is None
    sizes = {"smc": 0, "nn-simple": 15, "nn-composite": 17}
    for kind, n in sizes.items():
        c = _make(kind)
        assert isinstance(c, Controller) and c.kind == kind and c.n_states == n
        assert c.initial_state().shape == (n,)
    assert _make("nn-composite", neurons=7).n_states == 9
    # robust: + soft-start reference (2), filtered (u_0, f_L) (2), anti-windup chi (1)
    robust = {"smc": 2, "nn-simple": 20, "nn-composite": 22}
    for kind, n in robust.items():
        assert _make(kind, variant="robust").n_states == n


def test_registry_rejects_unknown_names():
    with pytest.raises(ValueError, match="nn-composite"):
        _make("mpc")
    with pytest.raises(ValueError, match="k_C"):  # the law's own check, beyond the scenario's
        SlidingModeController(PAPER_PLANT, start=0.0, gains={"kc": 1.0})
    with pytest.raises(ValueError, match="sigma_max"):
        _make("nn-simple", input_scales={"velocity": 1.0})
    with pytest.raises(ValueError):
        _make("smc", max_force=0.0)
    with pytest.raises(ValueError):
        _make("smc", sensor_noise=-1.0)
    with pytest.raises(ValueError, match="robust"):
        _make("smc", variant="literal")


# -- control law ---------------------------------------------------------------------------
def test_sliding_surface_and_smc_command():
    assert sliding_surface(0.5, -2.0, 12.0) == pytest.approx(4.0)
    c = _make("smc")
    c.begin_step(0.0, 0.3, 0.4, 0.7, np.zeros(0))
    out = c.evaluate(0.0, 0.3, 0.4, 0.7, np.zeros(0))
    f = (0.7 - 2.48 * 0.3) / 1.571
    s = 0.4 + 12 * 0.3
    assert out.u == pytest.approx(1.571 * (-f - 1.5 * s - 12 * 0.4))
    assert out.delta_hat == 0.0 and out.dz.shape == (0,)
    assert out.du_dlift == -1.0  # the law cancels the sensed lift one for one


def test_soft_start_reference_hand_values():
    """y_d = (y0 + (v0 + w y0) tau) e^(-w tau): starts on the state, s(start) = 0."""
    y0, v0, w = 0.6, -0.3, 1.2
    assert soft_reference(0.0, y0, v0, w) == pytest.approx((y0, v0, -w * (2 * v0 + w * y0)))
    tau, h = 0.7, 1e-5
    yd = [soft_reference(tau + k * h, y0, v0, w)[0] for k in (-1, 0, 1)]
    _, vd, ad = soft_reference(tau, y0, v0, w)
    assert yd[1] == pytest.approx((y0 + (v0 + w * y0) * tau) * math.exp(-w * tau))
    assert vd == pytest.approx((yd[2] - yd[0]) / (2 * h), rel=1e-8)
    assert ad == pytest.approx((yd[2] - 2 * yd[1] + yd[0]) / h**2, rel=1e-4)
    c = _make("smc", variant="robust")  # rate soft_start * omega_n
    z = c.initial_state(y0, v0, 0.2)
    out = c.evaluate(0.0, y0, v0, 0.2, z)
    f = PAPER_PLANT.f(y0, v0, 0.2)
    w_n = OMEGA_N
    assert out.u == pytest.approx(1.571 * (-f - w_n * (2 * v0 + w_n * y0)))  # s = e' = 0


def test_off_before_start_and_composite_initial_state():
    """Before the body's switch_on the controller is not evaluated: u = 0, z frozen."""
    from vivsim.body.base import LinearForce
    from vivsim.body.spring import Axis, SpringMountedCylinder

    c = make("nn-composite", start=100.0, variant="paper")
    z = c.initial_state(y=0.4, vy=-0.3)
    np.testing.assert_array_equal(z, np.r_[np.zeros(15), 0.4, -0.3])
    st = SpringMountedCylinder(PAPER_PLANT.mass, Axis(False, 0.0, 0.0), Axis(True, PAPER_PLANT.stiffness, 0.0),
                   controller=c)  # fmt: skip
    q = np.array([0.0, 0.4, 0.0, -0.3])
    _, z1, values = st.advance(50.0, 0.01, q, z, LinearForce.constant(0.0, 1.0), 1.0)
    assert values.u == 0.0 and np.array_equal(z1, z)
    z = st.switch_on(0.4, -0.3, 1.0)
    _, z1, values = st.advance(100.0, 0.01, q, z, LinearForce.constant(0.0, 1.0), 1.0)
    assert values.u != 0.0 and not np.array_equal(z1, z)


def test_saturation_applies_to_plant_and_estimator():
    c = _make("nn-composite", max_force=0.5)
    z = c.initial_state(0.6, 0.0)
    c.begin_step(0.0, 0.6, 0.0, 0.0, z)
    out = c.evaluate(0.0, 0.6, 0.0, 0.0, z)
    assert out.u == -0.5 and out.du_dlift == 0.0
    f = PAPER_PLANT.f(0.6, 0.0, 0.0)
    assert out.dz[-1] == pytest.approx(f + B * out.u)  # W = 0, e_D = 0: y_hat'' = f + b u


def test_robust_network_inputs_are_filtered_nominal_command_and_lift():
    """Robust variant: the network sees the states (u_0, f_L) of a low-pass filter whose
    input is the command without the network, so Delta_hat never feeds back into itself."""
    c = _make("nn-simple", variant="robust")
    z = c.initial_state(0.1, 0.2, 0.3)
    z[c.layout["w"]] = np.random.default_rng(0).normal(size=15)
    u0, lift0 = z[c.layout["filter"]]
    assert lift0 == 0.3
    out = c.evaluate(0.0, 0.1, 0.2, 0.3, z)
    assert out.delta_hat == pytest.approx(c.weights(z) @ c.network.activations(0.1, 0.2, u0, 0.3))
    u_nominal = out.u + out.delta_hat * 1.571
    assert u_nominal == pytest.approx(u0)  # initialised on the nominal command
    z2 = z.copy()
    z2[c.layout["w"]] *= 3.0  # another Delta_hat: the filter's input is unchanged
    out2 = c.evaluate(0.0, 0.1, 0.2, 0.3, z2)
    np.testing.assert_allclose(out2.dz[c.layout["filter"]], out.dz[c.layout["filter"]], atol=1e-12)
    assert out.dz[c.layout["filter"]][1] == 0.0  # lift on its filtered value


def test_nn_input_is_previous_command_latched_per_step():
    c = _make("nn-simple")
    z = np.random.default_rng(0).normal(size=15)
    c.begin_step(0.0, 0.1, 0.2, 0.3, z)
    a = c.evaluate(0.0, 0.1, 0.2, 0.3, z).delta_hat
    c.end_step(4.0)  # stored, seen only from the next begin_step
    assert c.evaluate(0.0, 0.1, 0.2, 0.9, z).delta_hat == a  # the paper variant: sampled
    c.begin_step(0.01, 0.1, 0.2, 0.3, z)
    b = c.evaluate(0.0, 0.1, 0.2, 0.3, z).delta_hat
    assert b == pytest.approx(z @ c.network.activations(0.1, 0.2, 4.0, 0.3)) and b != a


@pytest.mark.parametrize("variant", ["paper", "robust"])
@pytest.mark.parametrize("kind", ["nn-simple", "nn-composite"])
def test_zero_learning_rate_reduces_to_smc_exactly(kind, variant):
    kw = dict(t_end=20.0, y0=0.6, lift=lambda t: 0.8 * np.sin(OMEGA_N * t), added_mass=0.785)
    smc = simulate(_make("smc", variant=variant), **kw)
    nn = simulate(_make(kind, gains={"Gamma": 0.0}, variant=variant), **kw)
    np.testing.assert_array_equal(nn.y, smc.y)
    np.testing.assert_array_equal(nn.u, smc.u)
    assert not nn.z[:, :15].any() and not nn.delta_hat.any()


# -- RBF network ---------------------------------------------------------------------------
def test_rbf_activation_values_and_seed():
    net = RBFNetwork.random(15, seed=1)
    assert net.centres.shape == (15, 4) and net.widths.shape == (15,)
    assert np.all(np.abs(net.centres) <= 1) and np.all((net.widths >= 0.5) & (net.widths <= 1.5))
    x0 = net.centres[3] * net.scales
    mu = net.activations(*x0)
    assert mu[3] == 1.0 and np.all((mu > 0) & (mu <= 1))
    d = np.array([0.1, 0, 0, 0])  # a step of 0.1 scaled units along y
    expected = math.exp(-0.01 / (2 * net.widths[3] ** 2))
    assert net.activations(*(x0 + d * net.scales))[3] == pytest.approx(expected)
    np.testing.assert_array_equal(RBFNetwork.random(15, seed=1).centres, net.centres)
    assert not np.array_equal(RBFNetwork.random(15, seed=2).centres, net.centres)


def test_plant_scales_from_the_scenario():
    """y ~ D, y' ~ omega_n D, u ~ K D, f_L ~ rho U^2 D / 2; widths from the centres' spacing."""
    sc = plant_scales(PAPER_PLANT, neurons=16)
    assert sc["y"] == 1.0 and sc["lift"] == 0.5 and sc["u"] == 2.48
    assert sc["vy"] == pytest.approx(math.sqrt(2.48 / 1.571))
    assert fill_distance(16) == pytest.approx(1.0) and (sc["sigma_min"], sc["sigma_max"]) == (1, 2)
    net = RBFNetwork.for_plant(16, 3, PAPER_PLANT)
    np.testing.assert_array_equal(net.scales, [1.0, sc["vy"], 2.48, 0.5])
    assert np.all(np.abs(net.centres) <= 1) and np.all((net.widths >= 1) & (net.widths <= 2))
    # even coverage: every centre's nearest neighbour is closer than uniform draws leave holes
    d = np.linalg.norm(net.centres[:, None] - net.centres[None], axis=2) + 9 * np.eye(16)
    assert d.min(axis=1).max() < 1.5
    np.testing.assert_array_equal(RBFNetwork.for_plant(16, 3, PAPER_PLANT).centres, net.centres)
    stiff = NominalPlant(mass=1.571, stiffness=4 * 2.48)  # Ur halved: scales follow
    assert RBFNetwork.for_plant(16, 3, stiff).scales[2] == pytest.approx(4 * 2.48)


# -- uncertainty ---------------------------------------------------------------------------
def test_uncertainty_components_paper_values():
    unc = Uncertainty()  # paper: on at 105 s, -0.2 K y, -0.2 b, 0.5 sin(pi t / 2)
    assert unc.components(104.9, 0.5, 2.0) == (0.0, 0.0, 0.0) and unc.delta(100.0, 1, 1) == 0
    t, y, u = 106.5, 0.5, 2.0
    d1, d2u, d3 = unc.components(t, y, u)
    assert d1 == pytest.approx(-0.2 * 2.48 * 0.5)
    assert d2u == pytest.approx(-0.2 * B * 2.0)
    assert d3 == pytest.approx(0.5 * math.sin(math.pi * t / 2))
    assert unc.delta(t, y, u) == pytest.approx(d1 + d2u + d3)


# -- controllability -----------------------------------------------------------------------
def test_controllability_symbolic_closed_form():
    sym = controllability_matrix()
    b, a = sym["b"], sym["actuator_fraction"]
    assert sp.simplify(sym["det"] + (b + a * b) ** 2) == 0
    assert sym["M"][0, 0] == 0 and sp.simplify(sym["M"][1, 0] - b * (1 + a)) == 0


@given(st.floats(0.01, 10.0), st.floats(-3.0, 3.0))
def test_controllability_det_numeric(b, a):
    """sympy's det M equals the closed form the runs and the report use (written once)."""
    assert controllability_det(b, a) == pytest.approx(controllability_determinant(b, a),
                                                       rel=1e-12, abs=1e-15)  # fmt: skip


def test_controllable_unless_actuator_lost():
    assert is_controllable(-0.2) and is_controllable(0.0)
    assert not is_controllable(-1.0)
    assert controllability_det(B, -0.2) == pytest.approx(-((0.8 / 1.571) ** 2))

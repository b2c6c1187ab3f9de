"""`controller.gains.scaling: plant` (vivsim.control.sliding_parameters.scaled_defaults): the
unset gains follow the plant's omega_n, the set ones win, the paper variant refuses it,
and the learning loop keeps its place relative to the plant, which absolute gains do not."""

import pytest

from vivsim.common.errors import ScenarioError
from vivsim.control.base import PAPER_PLANT
from vivsim.control.learning_loop import activation_energy, loop_damping
from vivsim.scenario import load_text, with_overrides
from vivsim.scenario.packaged import path_of
from vivsim.simulation.loop import Simulation

BASE = load_text(path_of("wake/wake-free").read_text())


def _controller(ur: float, scaling: str, kind: str = "nn-composite", **gains):
    loaded = with_overrides(BASE, **{
        "structure": {"dof": ["x", "y"], "mass_ratio": 2.0, "reduced_velocity": ur},
        "controller": {"kind": kind, "start": 100.0, "gains": {"scaling": scaling, **gains}}})
    return Simulation(loaded).controller


def test_rates_follow_omega_n_and_gamma_its_square():
    absolute, scaled = _controller(8.0, "absolute"), _controller(8.0, "plant")
    r = scaled.plant.omega_n / PAPER_PLANT.omega_n
    assert r == pytest.approx(5.0 / 8.0, rel=1e-3)  # omega_n = 2 pi U / (Ur D) at fixed U, D
    for k in ("lambda", "k_C", "lambda_D", "k_SE"):
        assert scaled.gains[k] == pytest.approx(absolute.gains[k] * r, rel=1e-12), k
    assert scaled.gains["Gamma"] == pytest.approx(absolute.gains["Gamma"] * r * r, rel=1e-12)
    assert scaled.gains["k_D"] == absolute.gains["k_D"]


def test_at_the_papers_plant_the_scaled_gains_are_the_papers():
    scaled, absolute = _controller(5.0, "plant"), _controller(5.0, "absolute")
    for k, v in absolute.gains.items():  # the paper's K is rounded: omega_n agrees to 2e-4
        assert scaled.gains[k] == pytest.approx(v, rel=5e-4), k


def test_gains_given_are_kept():
    c = _controller(8.0, "plant", k_C=2.0)
    assert c.gains["k_C"] == 2.0 and c.gains["k_SE"] == 2.0  # the robust rule k_SE = k_C
    assert c.gains["lambda"] == pytest.approx(12.0 * 5.0 / 8.0, rel=1e-3)


def test_the_learning_loop_keeps_its_place_relative_to_the_plant():
    """Its poles scale with omega_n when k ~ omega_n and Gamma ~ omega_n^2 (the network's
    inputs are scaled by the plant, so |mu|^2 at rest does not move): the same damping and
    the same frequency in units of omega_n at every Ur. With absolute gains the damping
    stays but the loop's frequency stays put in rad/s while omega_n moves with 1/Ur."""
    def loop(c):
        d = loop_damping(c.gains, activation_energy(c.network), composite=True)
        return d.damping_ratio, d.frequency / c.plant.omega_n

    scaled = [loop(_controller(ur, "plant")) for ur in (3.0, 5.0, 9.0)]
    absolute = [loop(_controller(ur, "absolute")) for ur in (3.0, 9.0)]
    for zeta, w in scaled:
        assert zeta == pytest.approx(scaled[1][0], rel=1e-3)
        assert w == pytest.approx(scaled[1][1], rel=1e-3)
    assert absolute[1][1] == pytest.approx(3.0 * absolute[0][1], rel=1e-3)  # 9 / 3


def test_the_paper_variant_refuses_plant_scaling():
    with pytest.raises(ScenarioError, match=r"controller.gains.scaling: 'plant' scales the "
                                            r"robust variant's gains"):  # fmt: skip
        with_overrides(BASE, controller={"kind": "smc", "start": 100.0, "variant": "paper",
                                         "gains": {"scaling": "plant"}})  # fmt: skip

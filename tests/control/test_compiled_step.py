"""The compiled controlled step (vivsim.control.kernels, vivsim.body.rk4.controlled_rk4)
gives the Python step's bits: every built-in controller and variant, saturated or not,
with sensor noise, with and without the uncertainty and the added mass."""

from __future__ import annotations

import numpy as np
import pytest
from plant import PAPER_PLANT, make

from vivsim.body.base import LinearForce
from vivsim.body.spring import Axis, SpringMountedCylinder
from vivsim.control.uncertainty import Uncertainty

pytestmark = pytest.mark.verification

CASES = [
    ("smc", {"variant": "paper"}),
    ("smc", {"variant": "robust", "max_force": 0.6}),
    ("nn-simple", {"variant": "paper", "sensor_noise": 0.01}),
    ("nn-simple", {"variant": "robust", "max_force": 0.4}),
    ("nn-composite", {"variant": "paper", "max_force": 0.5}),
    ("nn-composite", {"variant": "robust", "sensor_noise": 0.01, "network": {"neurons": 20}}),
    ("pid", {"max_force": 0.3}),
    ("pid", {"sensor_noise": 0.01}),
    ("lqr", {"lqr": {"cancel_lift": True}, "max_force": 0.5}),
    ("lqr", {}),
    ("lqr", {"lqr": {"lag": 0.8}, "max_force": 0.5}),
    ("external", {"max_force": 0.2}),
]


def _run(kind, keys, compiled, added_mass, uncertainty, steps=60, dt=0.05):
    c = make(kind, start=0.0, **keys)
    body = SpringMountedCylinder(PAPER_PLANT.mass, Axis(True, 2.0, 0.01),
                                 Axis(True, PAPER_PLANT.stiffness, 0.02), substeps=3,
                                 controller=c, uncertainty=uncertainty)  # fmt: skip
    body.compiled = compiled
    q = np.array([0.05, 0.4, 0.1, -0.2])
    z = body.switch_on(q[1], q[3], 0.3)
    out = []
    for k in range(steps):
        t = k * dt
        if kind == "external":
            c.hold(0.5 * np.sin(t))
        g0, g1 = 0.8 * np.sin(1.2 * t), 0.8 * np.sin(1.2 * (t + dt))
        force = LinearForce(0.3, g0, 0.31, g1, added_mass)
        q, z, values = body.advance(t, dt, q, z, force, g0)
        out.append(np.r_[q, z, [getattr(values, f) for f in values.__dataclass_fields__]])
    return np.array(out)


@pytest.mark.parametrize("added_mass", [0.0, 0.785])
@pytest.mark.parametrize("with_uncertainty", [False, True])
@pytest.mark.parametrize(("kind", "keys"), CASES, ids=[f"{k}-{i}" for i, (k, _) in
                                                        enumerate(CASES)])
def test_compiled_step_equals_the_python_step_bit_for_bit(kind, keys, added_mass,
                                                           with_uncertainty):
    unc = Uncertainty(start=0.7) if with_uncertainty else None
    python = _run(kind, keys, False, added_mass, unc)
    compiled = _run(kind, keys, True, added_mass, unc)
    assert np.abs(python[:, 1]).max() > 0  # the body moves
    np.testing.assert_array_equal(compiled.view(np.int64), python.view(np.int64))


def test_an_uncertainty_without_a_controller_is_compiled_too():
    body = SpringMountedCylinder(1.0, Axis(False, 0.0, 0.0), Axis(True, 3.0, 0.0),
                                 uncertainty=Uncertainty(start=0.0))  # fmt: skip
    runs = []
    for compiled in (False, True):
        body.compiled = compiled
        q, z = np.array([0.0, 0.2, 0.0, 0.0]), np.zeros(0)
        for k in range(40):
            q, z, _ = body.advance(0.05 * k, 0.05, q, z, LinearForce.constant(0.0, 0.1, 0.5),
                                   0.1)  # fmt: skip
        runs.append(q)
    np.testing.assert_array_equal(runs[0], runs[1])

"""Lie-bracket controllability of the y axis (paper 'Nonlinear Controllability Analysis').

State space x = [x1, x2] = [y, y'], x' = f(x) + g(x) u with
f(x) = [x2, (f_L(x) - K x1)/m + Delta1(x)], g = [0, b + Delta2], Delta1 = c K x1 (c the
stiffness fraction), Delta2 = a b (a the actuator fraction); f_L is left an unknown function of
the state, as in the paper. M = [g, [f, g]] and det M = -(b + Delta2)^2, computed by sympy.

Sign convention: the paper states [f, g] = (dg/dx) f - (df/dx) g but prints the bracket
[b + Delta2, (b + Delta2)(...)], which is the opposite sign, -(dg/dx) f + (df/dx) g. We use the
sign that reproduces the paper's printed M and det M = -(b + Delta2)^2 (the paper's section
'Controllability'); the other sign gives +(b + Delta2)^2. Either way M is full rank iff
b + Delta2 != 0, i.e. controllable unless the actuator is lost (a = -1).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from vivsim.control.base import PAPER_PLANT


def lie_bracket(f: sp.Matrix, g: sp.Matrix, x: sp.Matrix) -> sp.Matrix:
    """[f, g] = (df/dx) g - (dg/dx) f, the sign of the paper's printed result (module doc)."""
    return f.jacobian(x) * g - g.jacobian(x) * f


@lru_cache(maxsize=1)
def controllability_matrix() -> dict[str, sp.Basic]:
    """The sympy objects: symbols, the vector fields f and g, [f, g], M and det M."""
    x1, x2 = sp.symbols("x1 x2", real=True)
    m, K, b = sp.symbols("m K b", positive=True)
    c, a = sp.symbols("stiffness_fraction actuator_fraction", real=True)
    x = sp.Matrix([x1, x2])
    f_L = sp.Function("f_L")(x1, x2)
    delta1 = c * K * x1
    delta2 = a * b
    f = sp.Matrix([x2, (f_L - K * x1) / m + delta1])
    g = sp.Matrix([0, b + delta2])
    bracket = sp.simplify(lie_bracket(f, g, x))
    M = sp.Matrix.hstack(g, bracket)
    det = sp.factor(sp.simplify(M.det()))
    return {
        "x": x,
        "m": m,
        "K": K,
        "b": b,
        "stiffness_fraction": c,
        "actuator_fraction": a,
        "f": f,
        "g": g,
        "bracket": bracket,
        "M": M,
        "det": det,
    }


@lru_cache(maxsize=1)
def _det_function():
    sym = controllability_matrix()
    det = sym["det"]
    # det M must not depend on the state or the lift; only on b and the actuator fraction
    extra = det.free_symbols - {sym["b"], sym["actuator_fraction"]}
    if extra or det.atoms(sp.Function):
        raise RuntimeError(f"det M depends on more than b and Delta2: {det}")
    return sp.lambdify((sym["b"], sym["actuator_fraction"]), det, modules="math")


def controllability_det(b: float, actuator_fraction: float = 0.0) -> float:
    """det M = -(b (1 + actuator_fraction))^2, evaluated from the symbolic result."""
    return float(_det_function()(b, actuator_fraction))


def is_controllable(actuator_fraction: float = 0.0, b: float = PAPER_PLANT.b) -> bool:
    """M full rank (det M != 0); false only when Delta2 = -b, no actuator left."""
    det = controllability_det(b, actuator_fraction)
    return abs(det) > 1e-12 * b * b

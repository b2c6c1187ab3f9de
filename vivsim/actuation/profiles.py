"""Wall-velocity patterns of the flow actuators per unit command: pure functions of the
wall's angles (no grid object, no scenario).

A pattern is (normal, tangential): the wall-normal velocity at the cell-centre angles
theta_c and the tangential velocity at the face angles theta_f, relative to the body's
translation, for a command of 1. The wall velocity is the rigid one plus command times it.
"""

from __future__ import annotations

import math

import numpy as np

from vivsim.common.units import DIAMETER


def rotation_pattern(theta_c: np.ndarray, theta_f: np.ndarray, speed: float = 1.0):
    """alpha = Omega R / U = 1: the wall moves at U along +e_theta (counter-clockwise)."""
    return np.zeros(theta_c.size), np.full(theta_f.size, float(speed))


def slot_profile(theta: np.ndarray, centre: float, width: float) -> np.ndarray:
    """cos(pi (theta - centre) / width) inside the slot |theta - centre| < width/2, else 0
    (Rabault et al. 2019's profile: zero at the slot's edges); angles in radians."""
    d = np.angle(np.exp(1j * (theta - centre)))  # wrapped to (-pi, pi]
    inside = np.abs(d) < 0.5 * width
    return np.where(inside, np.cos(math.pi * d / width), 0.0)


def covered_cells(n_theta: int, angle_deg: float, width_deg: float) -> int:
    """How many wall cells of an n_theta grid (cell centres at (i + 1/2) 2 pi / n_theta)
    the slot centred at angle_deg covers: where its profile is nonzero."""
    theta_c = (np.arange(n_theta) + 0.5) * (2.0 * math.pi / n_theta)
    shape = slot_profile(theta_c, math.radians(angle_deg), math.radians(width_deg))
    return int(np.count_nonzero(shape))


def jets_pattern(theta_c: np.ndarray, theta_f: np.ndarray, radius: float, angles_deg,
                 width_deg: float, weights):
    """Q = 1: slot i carries weight_i through a cosine profile, its discrete flux
    sum(v R dtheta) over the wall cells exactly weight_i (so zero net flux to round-off
    for weights that sum to 0). A slot narrower than two cells is refused."""
    dtheta = 2.0 * math.pi / theta_c.size
    width = math.radians(width_deg)
    normal = np.zeros(theta_c.size)
    for angle, weight in zip(angles_deg, weights):
        shape = slot_profile(theta_c, math.radians(angle), width)
        cells = int(np.count_nonzero(shape))
        if cells < 2:
            raise ValueError(f"actuator.jets.width: {width_deg:g} degrees covers {cells} wall "
                             f"cell(s) of this grid ({theta_c.size} around); allowed: at "
                             f"least 2, a width > {2 * math.degrees(dtheta):.3g} degrees")
        normal += weight * shape / (shape.sum() * radius * dtheta)
    return normal, np.zeros(theta_f.size)


def peak_wall_speed(pattern) -> float:
    """The largest wall speed of the pattern per unit command."""
    return float(max(np.abs(pattern[0]).max(), np.abs(pattern[1]).max()))


def peak_speed_per_command(p) -> float:
    """The pattern's largest wall speed per unit command in closed form (no grid): U for
    the rotation (alpha = 1), the cosine's peak (pi/2) |w_i| / (R width) for the jets."""
    if p.kind == "rotation":
        return 1.0
    if p.kind == "jets":
        width = math.radians(p.jets.width)
        return 0.5 * math.pi * max(abs(w) for w in p.jets.weights) / (0.5 * DIAMETER * width)
    return 0.0

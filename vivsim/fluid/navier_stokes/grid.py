"""Body-fitted polar O-grid around the cylinder, staggered (MAC) storage.

Layout, index [j, i] with j radial (wall to far field) and i angular (theta contiguous,
so the FFTs in theta run over contiguous memory):

- pressure p[j, i] at cell centres (r_c[j], theta_c[i]),        shape (n_r, n_theta)
- radial velocity u_r[j, i] at radial faces (r_f[j], theta_c[i]), shape (n_r + 1, n_theta);
  j = 0 is the wall, j = n_r the outer boundary
- angular velocity u_theta[j, i] at angular faces (r_c[j], theta_f[i]), shape (n_r, n_theta);
  theta_f[i] = i dtheta is the face between cells i - 1 and i

theta is measured from the +x axis (downstream), counter-clockwise.
"""

from __future__ import annotations

import math

import numpy as np

CYLINDER_RADIUS = 0.5  # D = 1


class PolarGrid:
    """Radial faces stretched geometrically, theta uniform and periodic.

    `wall_spacing=None` gives the log-polar grid r_f[j] = R q^j, whose cells all have the
    same aspect ratio dr / (r dtheta) (close to 1 when n_r ~ ln(r_outer/R) / dtheta). A
    given `wall_spacing` fixes the first radial cell and the ratio q is solved so that
    n_r cells reach r_outer (extra wall clustering when it is smaller than the log-polar one).
    """

    def __init__(self, n_theta: int, n_r: int, r_outer: float, wall_spacing: float | None):
        self.n_theta, self.n_r, self.r_outer = int(n_theta), int(n_r), float(r_outer)
        r0 = CYLINDER_RADIUS
        if wall_spacing is None:
            r_f = r0 * (r_outer / r0) ** (np.arange(n_r + 1) / n_r)
        else:
            q = _stretching_ratio(wall_spacing, n_r, r_outer - r0)
            r_f = r0 + wall_spacing * np.concatenate(([0.0], np.cumsum(q ** np.arange(n_r))))
        r_f[0], r_f[-1] = r0, r_outer
        self.r_f = r_f
        self.dr = np.diff(r_f)  # cell widths, (n_r,)
        self.r_c = 0.5 * (r_f[1:] + r_f[:-1])
        # centre-to-centre distances at the faces; the end ones run to the boundary
        delta = np.empty(n_r + 1)
        delta[1:-1] = np.diff(self.r_c)
        delta[0] = self.r_c[0] - r0
        delta[-1] = r_outer - self.r_c[-1]
        self.delta = delta
        self.r_m = np.empty(n_r + 1)  # radius of the u_r control volumes (exact mean)
        self.r_m[1:-1] = 0.5 * (self.r_c[1:] + self.r_c[:-1])
        self.r_m[0], self.r_m[-1] = r0, r_outer
        self.dtheta = 2.0 * math.pi / n_theta
        self.theta_c = (np.arange(n_theta) + 0.5) * self.dtheta
        self.theta_f = np.arange(n_theta) * self.dtheta
        self.wall_spacing = float(self.dr[0])

    @property
    def cells(self) -> int:
        return self.n_theta * self.n_r

    def aspect_ratio_wall(self) -> float:
        """dr / (r dtheta) of the first cell (1 = square)."""
        return float(self.dr[0] / (self.r_c[0] * self.dtheta))


def _stretching_ratio(h0: float, n: int, length: float) -> float:
    """Geometric ratio q with h0 (1 + q + ... + q^(n-1)) = length."""
    if h0 * n >= length:
        raise ValueError(f"wall_spacing {h0} too large for {n} cells over {length}")
    # bisection to round-off: the length grows monotonically with q (scipy.optimize, the
    # obvious tool, costs every run ~50 MB of memory for this one root)
    lo, hi = 1.0 + 1e-12, 2.0
    while hi - lo > 4e-16 * hi:
        mid = 0.5 * (lo + hi)
        if h0 * (mid**n - 1.0) / (mid - 1.0) > length:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)

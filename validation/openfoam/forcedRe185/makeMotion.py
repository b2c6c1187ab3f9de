#!/usr/bin/env python3
"""constant/motion.dat for tabulated6DoFMotion: y(t) = A r(t) sin(2 pi f t).

r is vivsim's quintic ramp 10 s^3 - 15 s^4 + 6 s^5, s = t / (NRAMP / f) clipped to [0, 1];
one row per time step.  usage: makeMotion.py f [A] [NRAMP] [DT] [TEND]
"""
import math
import sys


def main(argv):
    args = [float(a) for a in argv]
    f = args[0]
    amplitude, n_ramp, dt, t_end = (args[1:] + [0.2, 3.0, 0.008, 150.0][len(args) - 1:])[:4]
    ramp_time = n_ramp / f
    n = int(round((t_end + 2.0) / dt)) + 1
    with open("constant/motion.dat", "w") as out:
        out.write(f"{n}\n(\n")
        for i in range(n):
            t = i * dt
            s = min(max(t / ramp_time, 0.0), 1.0) if ramp_time > 0 else 1.0
            r = s**3 * (10 - 15 * s + 6 * s * s)
            y = amplitude * r * math.sin(2 * math.pi * f * t)
            out.write(f"({t:.10g} ((0 {y:.12g} 0) (0 0 0)))\n")
        out.write(")\n")


if __name__ == "__main__":
    main(sys.argv[1:])

#!/usr/bin/env python3
"""constant/motion.dat for tabulated6DoFMotion: y(t) = A r(t) sin(2 pi f t), vivsim's quintic ramp
r = 10 s^3 - 15 s^4 + 6 s^5, s = t / (NRAMP / f) clipped to [0, 1]; one row per time step.
usage: makeMotion.py f [A] [NRAMP] [DT] [TEND]"""
import sys, math
f = float(sys.argv[1]); A = float(sys.argv[2]) if len(sys.argv) > 2 else 0.2
nr = float(sys.argv[3]) if len(sys.argv) > 3 else 3.0
dt = float(sys.argv[4]) if len(sys.argv) > 4 else 0.008
tend = float(sys.argv[5]) if len(sys.argv) > 5 else 150.0
T = nr / f
n = int(round((tend + 2.0) / dt)) + 1
with open("constant/motion.dat", "w") as o:
    o.write("%d\n(\n" % n)
    for i in range(n):
        t = i * dt
        s = min(max(t / T, 0.0), 1.0) if T > 0 else 1.0
        r = s ** 3 * (10 - 15 * s + 6 * s * s)
        o.write("(%.10g ((0 %.12g 0) (0 0 0)))\n" % (t, A * r * math.sin(2 * math.pi * f * t)))
    o.write(")\n")

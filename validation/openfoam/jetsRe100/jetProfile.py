#!/usr/bin/env python3
"""Write the jet wall-normal velocity profile into 0/U (jet1, jet2) and check the slots.

v_n(theta) = (Q / (R w)) (pi/2) cos(pi (theta - theta_c) / w), |theta - theta_c| <= w/2,
outward (from the cylinder) positive; jet1 theta_c = 90 deg blows +Q, jet2 theta_c = 270 deg
sucks -Q. Evaluated at the face centres (theta = atan2(y, x)), U = v_n r_hat (no tangential
component). Reads 0/C (writeCellCentres, ascii) and constant/polyMesh (ascii) for the face
areas; prints each patch's discrete flux sum(U . r_hat |S|) and momentum flux.
"""
import json
import math
import re

import numpy as np

Q, R, W = 0.05, 0.5, math.radians(10.0)
JETS = {"jet1": (math.radians(90.0), +1.0), "jet2": (math.radians(270.0), -1.0)}


def read_list(txt, key):
    """nonuniform List<vector> of a patch in a field file's boundaryField"""
    pattern = key + r"\s*\{[^}]*?value\s+nonuniform\s+List<vector>\s*(\d+)\s*\((.*?)\)\s*;"
    m = re.search(pattern, txt, re.S)
    n = int(m.group(1))
    v = np.array([[float(x) for x in t.split()] for t in re.findall(r"\(([^()]*)\)", m.group(2))])
    assert len(v) == n, (key, n, len(v))
    return v


def boundary():
    txt = open("constant/polyMesh/boundary").read()
    out = {}
    for name, body in re.findall(r"(\w+)\s*\{([^}]*)\}", txt):
        nf = re.search(r"nFaces\s+(\d+)", body)
        sf = re.search(r"startFace\s+(\d+)", body)
        if nf and sf:
            out[name] = (int(sf.group(1)), int(nf.group(1)))
    return out


def foam_list(fn):
    txt = open(fn).read()
    txt = re.sub(r"FoamFile\s*\{.*?\}", "", txt, flags=re.S)
    txt = re.sub(r"//.*", "", txt)
    m = re.search(r"^\s*(\d+)\s*\(", txt, re.M)
    return txt[m.end():]


points_txt = foam_list("constant/polyMesh/points")
pts = np.array([[float(x) for x in t.split()] for t in re.findall(r"\(([^()]*)\)", points_txt)])
faces_txt = foam_list("constant/polyMesh/faces")
faces = [[int(x) for x in t.split()] for t in re.findall(r"\d+\(([^()]*)\)", faces_txt)]
bnd = boundary()
C = open("0/C").read()
U = open("0/U").read()
report = {}
for name, (tc, sgn) in JETS.items():
    cf = read_list(C, name)
    s, n = bnd[name]
    S = []
    for f in faces[s:s + n]:
        p = pts[f]
        S.append(0.5 * np.cross(p[2] - p[0], p[3] - p[1]))   # quad area vector
    S = np.array(S)
    area = np.linalg.norm(S, axis=1)
    th = np.arctan2(cf[:, 1], cf[:, 0])
    d = (th - tc + math.pi) % (2 * math.pi) - math.pi       # angle from the slot centre
    assert np.all(np.abs(d) <= W / 2 + 1e-9), (name, np.degrees(d))
    vn = sgn * (Q / (R * W)) * (math.pi / 2) * np.cos(math.pi * d / W)
    rh = np.stack([np.cos(th), np.sin(th), 0 * th], axis=1)
    u = vn[:, None] * rh
    # n_out of the cylinder = -S/|S| (S points out of the fluid, into the cylinder)
    nb = -S / area[:, None]
    flux = float(np.sum(np.sum(u * nb, axis=1) * area))
    mom = np.sum(u * (np.sum(u * nb, axis=1) * area)[:, None], axis=0)
    report[name] = {"faces": int(n), "theta_deg": np.degrees(th).round(3).tolist(),
                    "covered_arc_deg": float(np.degrees(np.sum(area) / R)),
                    "flux": flux, "momentum_flux_rho_int_u_un_dA": mom.tolist(),
                    "v_n_max": float(np.max(np.abs(vn)))}
    vals = "\n".join(f"({x[0]:.10g} {x[1]:.10g} {x[2]:.10g})" for x in u)
    entry = (f"{name}\n    {{\n        type fixedValue;\n"
             f"        value nonuniform List<vector> {n}\n(\n{vals}\n)\n;\n    }}\n")
    U, k = re.subn(name + r"\s*\{[^}]*\}", entry, U, count=1)
    assert k == 1, name
open("0/U", "w").write(U)
# also check that no remaining cylinder face lies in a slot
cc = read_list(C, "cylinder")
th = np.arctan2(cc[:, 1], cc[:, 0])
for name, (tc, _sign) in JETS.items():
    d = (th - tc + math.pi) % (2 * math.pi) - math.pi
    assert not np.any(np.abs(d) <= W / 2), ("cylinder face inside", name)
report["net_flux"] = report["jet1"]["flux"] + report["jet2"]["flux"]
report["Q"] = Q
print(json.dumps(report, indent=1))
json.dump(report, open("jetProfile.json", "w"), indent=1)

"""The 1-DOF gap (issue 14): vivsim, OpenFOAM and the literature at Re 150, m* = 2.56, Ur 5.

    python validation/openfoam/one_dof.py OPENFOAM_CASE
        [--vivsim results/runs/validation-1dof-ur05.00.h5] [--out results/validation/ONE_DOF.md]
    python validation/openfoam/one_dof.py --quick [OPENFOAM_CASE] [--out FILE]

OPENFOAM_CASE is a finished run of `oneDofRe150/` (`./Allrun 150`: 1 h 20 min of pimpleFoam
on one core, measured 2026-12-14 with the other core busy; peak RSS 175 MB).
Both records are analysed the same way, after the same saturation test
(that of vivsim.post.metrics.free_vibration_metrics), under each amplitude convention in use:
the largest |y| (vivsim's y_max), the mean of the positive peaks, half the mean
peak-to-peak, and sqrt(2) times the r.m.s. of y. The frequency is the FFT peak of y over
f_n (in vacuum).

--quick: vivsim's side from a 15 s 1-DOF run on the tiny grid, made first (its file and
ONE_DOF.md in --out's folder or a temporary directory); OpenFOAM's where OPENFOAM_CASE is
given and holds its motion record, else one line says it was skipped.
"""

from __future__ import annotations

import argparse
import glob
import re
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import harness  # noqa: E402

QUICK_END = 15.0


def openfoam_motion(case: Path) -> tuple[np.ndarray, np.ndarray]:
    """(t, y) of the body's centre from sixDoFRigidBodyState.dat."""
    rows = []
    for name in sorted(glob.glob(str(case / "postProcessing/motion/*/sixDoFRigidBodyState.dat"))):
        for line in open(name):
            if line.startswith("#") or not line.strip():
                continue
            centre = re.findall(r"\(([^)]*)\)", line)[1].split()
            rows.append((float(line.split()[0]), float(centre[1])))
    t, y = np.array(rows).T
    return t, y


def conventions(t: np.ndarray, y: np.ndarray, f_n: float) -> dict:
    # local_maxima: scipy.signal.find_peaks(x) with no options (tests/post), without its
    # ~1 s import
    from vivsim.post.metrics import dominant_frequency, local_maxima, saturation_time

    # as vivsim.post.metrics.free_vibration_metrics: skip the first fifth, then saturation
    growth = t >= t[0] + 0.2 * (t[-1] - t[0])
    t_sat = saturation_time(t[growth], y[growth])
    m = t >= t_sat
    tt, yy = t[m], y[m] - np.mean(y[m])
    peaks, troughs = local_maxima(yy), local_maxima(-yy)
    return {
        "window": f"{tt[0]:.1f}-{tt[-1]:.1f}",
        "max abs(y)": float(np.max(np.abs(y[m]))),
        "mean of peaks": float(np.mean(yy[peaks])),
        "half peak-to-peak": float(0.5 * (np.mean(yy[peaks]) - np.mean(yy[troughs]))),
        "sqrt(2) rms": float(np.sqrt(2) * np.std(yy)),
        "f_y/f_n": dominant_frequency(tt, yy) / f_n,
        "cycles": len(peaks),
    }


def where(value: float, low: float, high: float) -> str:
    """The value's place against a band, decided by the numbers."""
    if value > high:
        return f"{100 * (value / high - 1):.1f} % above its upper end"
    if value < low:
        return f"{100 * (1 - value / low):.1f} % below its lower end"
    return "inside it"


def conventions_of_ur_and_mass(runs: Path, low: float, high: float) -> list[str]:
    """Ur with f_n in still fluid (C_a = 1) instead of in vacuum: the literature's Ur 5 is
    vivsim's Ur 5 sqrt(m*/(m*+1)); vivsim's 1-DOF amplitude there, interpolated linearly
    between its sweep points. m*: the literature's m/(rho D^2) = 2 is m* = 8/pi = 2.546."""
    from vivsim.output.result_file import Result

    m_star = 2.56
    ur = 5.0 * np.sqrt(m_star / (m_star + 1.0))
    points = {}
    for u in (4.0, 5.0):
        path = runs / f"validation-1dof-ur{u:05.2f}.h5"
        if path.is_file():
            points[u] = float(Result(path).summary["y_max"])
    if len(points) < 2:
        return ["", "- (the 1-DOF sweep's Ur 4 and 5 runs are not in " + str(runs) + ")"]
    y = points[4.0] + (ur - 4.0) * (points[5.0] - points[4.0])
    return ["", f"- Ur with f_n in still fluid: the literature's Ur 5 is vivsim's Ur {ur:.2f}, "
            f"where vivsim's 1-DOF y_max/D is {y:.3f} (between {points[4.0]:.3f} at Ur 4 and "
            f"{points[5.0]:.3f} at Ur 5): {where(y, low, high)}, so that convention "
            + ("widens" if y > points[5.0] else "narrows") + " the gap.",
            f"- m*: the literature's m/(rho D^2) = 2 is m/(rho pi D^2/4) = {8 / np.pi:.3f}; vivsim "
            f"runs {m_star} ({100 * (m_star / (8 / np.pi) - 1):+.1f} % in mass)."]  # fmt: skip


def quick_vivsim_run(folder: Path) -> Path:
    """A 1-DOF run of the validation base at Ur 5 on the tiny grid, QUICK_END s, in `folder`."""
    from vivsim.scenario import load, with_overrides
    from vivsim.simulation import runner

    loaded = harness.shortened(load(ROOT / "scenarios/validation-sweep-base.yaml"), QUICK_END)
    loaded = with_overrides(loaded, **{"name": "validation-1dof-ur05.00", "structure.dof": ["y"],
                                       "structure.reduced_velocity": 5.0})
    path, _, _ = runner.run(loaded, out=folder / "validation-1dof-ur05.00.h5", force=True)
    return path


def has_motion(case: Path | None) -> bool:
    return case is not None and bool(glob.glob(
        str(case / "postProcessing/motion/*/sixDoFRigidBodyState.dat")))


def main(argv=None) -> None:
    from vivsim.common.reference import load_reference
    from vivsim.output.result_file import Result

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", type=Path, nargs="?", help="a finished run of oneDofRe150/")
    ap.add_argument("--vivsim", type=Path, default=None,
                    help="default results/runs/validation-1dof-ur05.00.h5 (--quick: a new run)")
    ap.add_argument("--out", type=Path, default=None, help="default results/validation/ONE_DOF.md")
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    a = ap.parse_args(argv)
    if a.case is None and not a.quick:
        ap.error("OPENFOAM_CASE is needed (a finished `oneDofRe150/Allrun 150`)")
    out = harness.output_file(a.out, harness.RESULTS / "validation" / "ONE_DOF.md", a.quick)
    if a.vivsim is None:
        a.vivsim = (quick_vivsim_run(out.parent) if a.quick
                    else ROOT / "results/runs/validation-1dof-ur05.00.h5")
    f_n = 1.0 / 5.0
    res = Result(a.vivsim)
    ts = res.timeseries
    rows = {"vivsim": conventions(np.asarray(ts["t"]), np.asarray(ts["y"]), f_n)}
    if has_motion(a.case):
        rows["OpenFOAM"] = conventions(*openfoam_motion(a.case), f_n)
    else:
        print(f"No OpenFOAM motion record ({a.case or 'no case given'}): the OpenFOAM side was "
              "skipped.")
    lit = load_reference()["sweep"]["one_dof_m2"]
    i = lit["ur"].index(5.0)
    low, high = lit["y_max_low"][i], lit["y_max_high"][i]
    keys = ["max abs(y)", "mean of peaks", "half peak-to-peak", "sqrt(2) rms", "f_y/f_n"]
    command = " ".join(["python validation/openfoam/one_dof.py", *(["--quick"] if a.quick else []),
                        *([str(a.case)] if a.case else [])])  # fmt: skip
    lines = [
        "# The 1-DOF gap: vivsim, OpenFOAM and the literature (Re 150, m* = 2.56, Ur 5)",
        "",
        f"Command: `{command}`. vivsim: `{a.vivsim.name}` "
        + ("(tiny grid, 15 s, --quick). " if a.quick else "(default grid, 200 s). ")
        + "OpenFOAM v1912: `validation/openfoam/oneDofRe150` "
        "(pimpleFoam, sixDoFRigidBodyMotion with a `line` constraint, 43,800 cells, "
        "dt = 0.01, fixed to t = 10 then free). Both analysed after the same saturation "
        "test. Literature: " + lit["label"] + f", y_max/D {low}-{high}.",
        "",
        "| code | window (s) | " + " | ".join(keys) + " | cycles |",
        "|---|---|" + "---|" * (len(keys) + 1),
    ]
    for code, r in rows.items():
        lines.append(f"| {code} | {r['window']} | "
                     + " | ".join(f"{r[k]:.4f}" for k in keys) + f" | {r['cycles']} |")  # fmt: skip
    v = rows["vivsim"]["max abs(y)"]
    spread = max(abs(rows[c][k] - rows[c]["max abs(y)"]) / rows[c]["max abs(y)"]
                 for c in rows for k in keys[:4])  # fmt: skip
    lines.append("")
    if "OpenFOAM" in rows:
        o = rows["OpenFOAM"]["max abs(y)"]
        lines.append(f"- vivsim against OpenFOAM (max abs(y)): {100 * (v / o - 1):+.2f} %.")
    lines += [f"- The four amplitude conventions differ by at most {100 * spread:.2f} % "
              f"within {'either code' if len(rows) > 1 else 'vivsim'}.",
              f"- Against the literature's band {low}-{high}: vivsim {where(v, low, high)}"
              + (f", OpenFOAM {where(rows['OpenFOAM']['max abs(y)'], low, high)}."
                 if "OpenFOAM" in rows else ".")]  # fmt: skip
    lines += conventions_of_ur_and_mass(a.vivsim.parent, low, high)
    harness.write_atomic(out, "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"\nwrote {out}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Analyse the OpenFOAM flow-actuation reference runs (numpy only) and update the JSON.

    python validation/openfoam/actuation.py RUN_DIR [RUN_DIR ...] [--out FILE] [--print]
    python validation/openfoam/actuation.py --quick [--out FILE]

--quick analyses a synthetic run (a lift of known amplitude and frequency written in
OpenFOAM's function-object format) and checks what it recovers: no OpenFOAM needed.

RUN_DIR is a run of one of this folder's actuation cases (its name is the case's:
rotatingRe100_a*, rotaryOscillationRe100, jetsRe100; forcedRe185_f<RATIO>, a run of
forcedRe185). Each run's entry in results/validation/openfoam_actuation.json (or --out) is
replaced; the others are kept.

Definitions (D = U = rho = 1, span 1; angles from +x, counter-clockwise; rotation
counter-clockwise positive):
  Cd = F_x / (0.5 rho U^2 D), Cl = F_y / (0.5 rho U^2 D)  (forceCoeffs: pressure + viscous
  stress integrated over the body's patches; no momentum flux),
  M_z = torque per unit span about the z axis through (0, 0) (forces/moment.dat, total),
  Cm = M_z / (0.5 rho U^2 D^2)  (counter-clockwise positive). forceCoeffs' own CmPitch is
  about -z in OpenFOAM v1912 (its pitch axis is rebuilt as dragDir x liftDir... = -z), so
  Cm = -CmPitch; this script takes M_z from moment.dat.
Window: the last 100 time units for the Re 100 cases, but from t = DEVELOPED_START at the
earliest; the last FORCED_WINDOW time units for the forced ones, from FORCED_START at the
earliest (their ramp ends by t = 19.2, 3 periods at f/f_0 = 0.8). `halves`: mean Cd and
Cl rms over each half of the window. Cl amplitude = (max - min) / 2 over the window; the
mean over whole lift cycles is given too.
Frequencies: FFT peak of Cl - mean (Hann window, zero padding) and upward zero crossings
of Cl - mean. Steady (no shedding): Cl amplitude < 1e-3 |mean Cl|.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
OUT = ROOT / "results" / "validation" / "openfoam_actuation.json"
#: the forced cases' window starts here at the earliest (D/U): 10 time units after the ramp
#: (which ends by t = 19.2), so that a run to t = 70 gives 40 (7.8 periods at f/f_0 = 1);
#: a longer run's window is its last FORCED_WINDOW time units, past a slower transient.
#: The entry's `halves` show whether the window's two halves agree (a developed state)
FORCED_START = 30.0
FORCED_WINDOW = 60.0
#: the other cases' window is their last 100 time units, but starts no earlier than this
#: (a shorter run's window is shorter, not polluted by the start-up)
DEVELOPED_START = 40.0


def _vec(s: str) -> list[float]:
    return [float(x) for x in s.strip("() \t").split()]


def read_dat(files: list[Path]) -> tuple[list[str], np.ndarray]:
    """An OpenFOAM function-object .dat (several restarts: the later file wins), vectors in
    parentheses flattened; returns the header's names and the rows."""
    hdr: list[str] = []
    rows: dict[float, list[float]] = {}
    for fn in files:
        for line in open(fn):
            if line.startswith("#"):
                if line.lstrip("# ").startswith("Time"):
                    hdr = line[1:].split()
                continue
            if not line.strip():
                continue
            vals: list[float] = []
            for tok in re.findall(r"\([^()]*\)|\S+", line):
                vals += _vec(tok) if tok.startswith("(") else [float(tok)]
            rows[vals[0]] = vals
    t = sorted(rows)
    return hdr, np.array([rows[k] for k in t])


def fo_files(run: Path, name: str, file: str) -> list[Path]:
    d = run / "postProcessing" / name
    if not d.is_dir():
        return []
    return sorted(
        (p / file for p in d.iterdir() if (p / file).is_file()), key=lambda p: float(p.parent.name)
    )


def spectrum_peak(t: np.ndarray, y: np.ndarray) -> float | None:
    if len(y) < 16 or np.ptp(y) == 0:
        return None
    dt = float(np.median(np.diff(t)))
    n = len(y)
    nfft = 1 << (int(np.log2(n)) + 4)
    spec = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(n), nfft))
    f = np.fft.rfftfreq(nfft, dt)
    spec[0] = 0.0
    return float(f[int(np.argmax(spec))])


def zero_crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    s = np.sign(y - y.mean())
    i = np.where((s[:-1] < 0) & (s[1:] >= 0))[0]
    yy = y - y.mean()
    return t[i] - yy[i] * (t[i + 1] - t[i]) / (yy[i + 1] - yy[i])


def stats(t: np.ndarray, cd: np.ndarray, cl: np.ndarray) -> dict:
    out = {
        "mean_Cd": float(cd.mean()),
        "Cd_rms": float(cd.std()),
        "Cd_amplitude": float(0.5 * np.ptp(cd)),
        "mean_Cl": float(cl.mean()),
        "Cl_amplitude": float(0.5 * np.ptp(cl)),
        "Cl_rms": float(cl.std()),
        "Cl_min": float(cl.min()),
        "Cl_max": float(cl.max()),
    }
    steady = out["Cl_amplitude"] < 1e-3 * abs(out["mean_Cl"]) or out["Cl_amplitude"] < 1e-6
    out["steady"] = bool(steady)
    out["shedding"] = not steady
    tz = zero_crossings(t, cl)
    if not steady and len(tz) >= 3:
        T = np.diff(tz)
        out["St_zero_crossings"] = float(1 / T.mean())
        out["lift_period_std"] = float(T.std())
        out["n_lift_cycles"] = int(len(tz) - 1)
        amps = [0.5 * np.ptp(cl[(t >= a) & (t < b)]) for a, b in zip(tz[:-1], tz[1:])]
        out["Cl_amplitude_cycle_mean"] = float(np.mean(amps))
        w = (t >= tz[0]) & (t <= tz[-1])
        out["St_fft"] = spectrum_peak(t[w], cl[w])
        out["mean_Cd_whole_cycles"] = float(cd[w].mean())
        out["mean_Cl_whole_cycles"] = float(cl[w].mean())
    else:
        out["St_zero_crossings"] = None
        out["St_fft"] = spectrum_peak(t, cl) if not steady else None
    return out


def _solver_log(logf: Path, t0: float) -> dict:
    """One pimpleFoam log: its first and last time, Courant maxima, clock time, header."""
    seg: dict = {"first": None, "last": None, "comax": 0.0, "comax_w": 0.0, "clock": None,
                 "header": []}
    cur = None
    for line in open(logf, errors="replace"):
        if line.startswith("Time = "):
            cur = float(line.split()[2])
            seg["first"] = cur if seg["first"] is None else seg["first"]
            seg["last"] = cur
        elif line.startswith("Courant Number") and cur is not None:
            c = float(line.split()[-1])
            if cur > 1.0:  # skip the impulsive start's first second
                seg["comax"] = max(seg["comax"], c)
            if cur >= t0:
                seg["comax_w"] = max(seg["comax_w"], c)
        elif line.startswith("ExecutionTime"):
            seg["clock"] = float(line.split()[6])
        elif line.startswith("Build") or line.startswith("Version") or line.startswith("Arch"):
            seg["header"].append(" ".join(line.split()))
    return seg


def _wall_and_rss(tf: Path) -> tuple[float | None, float | None]:
    """GNU time's wall clock (s) and peak resident set (MB) in a log.time."""
    txt = open(tf).read()
    wall = rss = None
    m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", txt)
    if m:
        wall = 0.0
        for part in m.group(1).split(":"):
            wall = wall * 60 + float(part)
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", txt)
    if m:
        rss = int(m.group(1)) / 1024
    return wall, rss


def solver_segments(run: Path, t0: float) -> list[dict]:
    """The run's pimpleFoam segments: log.pimpleFoam and each restart's log.pimpleFoam.<tag>
    with the log.time.<tag> of the same tag (a copy of another segment, the same first and
    last time, counted once), in time order; each has its simulated span and wall time."""
    segments, seen = [], set()
    for logf in sorted(run.glob("log.pimpleFoam*")):
        seg = _solver_log(logf, t0)
        if seg["first"] is None or (seg["first"], seg["last"]) in seen:
            continue
        seen.add((seg["first"], seg["last"]))
        tag = logf.name[len("log.pimpleFoam"):]
        tf = run / f"log.time{tag}"
        seg["wall"], seg["rss"] = _wall_and_rss(tf) if tf.is_file() else (None, None)
        segments.append(seg)
    return sorted(segments, key=lambda g: g["first"])


def log_info(run: Path, t0: float) -> dict:
    """The run's solver facts over all its segments (a run restarted from a later time has
    one log per segment): the time reached, the Courant maxima, the wall time and the wall
    time per simulated time unit (over the segments' simulated spans, overlaps included:
    each was computed)."""
    info: dict = {}
    segments = solver_segments(run, t0)
    if segments:
        info["max_Courant_after_t1"] = max(g["comax"] for g in segments)
        info["max_Courant_window"] = max(g["comax_w"] for g in segments)
        clocks = [g["clock"] for g in segments]
        info["clock_time_s"] = sum(clocks) if None not in clocks else None
        info["t_end_reached"] = max(g["last"] for g in segments)
        info["openfoam_header"] = segments[0]["header"]
        info["segments"] = [[g["first"], g["last"]] for g in segments]
        walls = [g["wall"] for g in segments]
        if None not in walls:
            info["wall_time_s"] = sum(walls)
        rss = [g["rss"] for g in segments if g["rss"] is not None]
        if rss:
            info["peak_rss_MB"] = max(rss)
    cm = run / "log.checkMesh"
    if cm.is_file():
        m = re.search(r"^\s*cells:\s+(\d+)", open(cm).read(), re.M)
        if m:
            info["cells"] = int(m.group(1))
    cd = (run / "system" / "controlDict").read_text()
    info["dt"] = float(re.search(r"^deltaT\s+([^;]+);", cd, re.M).group(1))
    info["endTime"] = float(re.search(r"^endTime\s+([^;]+);", cd, re.M).group(1))
    if info.get("wall_time_s") and segments:
        # each segment starts one step before its first logged time
        simulated = sum(g["last"] - g["first"] + info["dt"] for g in segments)
        info["wall_s_per_time_unit"] = info["wall_time_s"] / simulated
    try:
        info["openfoam_package"] = (
            subprocess.run(
                ["dpkg-query", "-W", "-f=${Version}", "openfoam"], capture_output=True, text=True
            ).stdout.strip()
            or None
        )
    except OSError:
        info["openfoam_package"] = None
    return info


def forces(run: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    hdr, c = read_dat(fo_files(run, "forceCoeffs", "coefficient.dat"))
    col = {n: i for i, n in enumerate(hdr)}
    t, cd, cl = c[:, 0], c[:, col["Cd"]], c[:, col["Cl"]]
    _, m = read_dat(fo_files(run, "forces", "moment.dat"))
    mz = np.interp(t, m[:, 0], m[:, 3])  # total (pressure + viscous) M_z
    return t, cd, cl, mz


def analyse(run: Path) -> tuple[str, dict]:
    case = run.name
    t, cd, cl, mz = forces(run)
    forced = case.startswith("forced")
    tend = float(t[-1])
    t0 = max(tend - (FORCED_WINDOW if forced else 100.0),
             FORCED_START if forced else DEVELOPED_START)
    w = t >= t0
    # the run's folder by its case name: where it ran on this machine is not kept
    e = {"case": case, "run_dir": run.name, "window": [float(t[w][0]), float(t[w][-1])]}
    e.update(stats(t[w], cd[w], cl[w]))
    mid = 0.5 * (t[w][0] + t[w][-1])
    halves = [w & (t < mid), w & (t >= mid)]
    e["halves"] = {"mean_Cd": [float(cd[h].mean()) for h in halves],
                   "Cl_rms": [float(cl[h].std()) for h in halves]}  # fmt: skip
    cm = mz / 0.5
    e["mean_Mz"] = float(mz[w].mean())
    e["mean_Cm"] = float(cm[w].mean())
    e["Cm_amplitude"] = float(0.5 * np.ptp(cm[w]))
    e["Cm_rms"] = float(cm[w].std())
    e["Cm_definition"] = (
        "Cm = M_z/(0.5 rho U^2 D^2), M_z torque per unit span about (0,0), "
        "counter-clockwise positive"
    )
    if case.startswith("rotatingRe100_a"):
        a = float(case.split("_a")[1])
        e.update(kind="constant rotation", Re=100, alpha=a, omega=2 * a)
        e["literature_note"] = (
            "shedding ends at Re 100 between alpha 1.8 and 2.0 "
            "(Kang, Choi & Lee 1999; Stojkovic et al. 2002)"
        )
    elif case.startswith("rotary"):
        e.update(
            kind="rotary oscillation",
            Re=100,
            alpha0=1.0,
            forcing_frequency=0.165,
            omega="2*alpha0*sin(2 pi f t)",
        )
        e["lift_dominant_frequency"] = e.get("St_fft")
        tw = t[w]
        om = 2 * math.pi * 0.165
        A = np.stack([np.sin(om * tw), np.cos(om * tw), np.ones_like(tw)], axis=1)
        for k, y in {"Cl": cl[w], "Cm": cm[w]}.items():
            a_, b_, _ = np.linalg.lstsq(A, y, rcond=None)[0]
            e[f"{k}_at_forcing_amplitude"] = float(math.hypot(a_, b_))
            e[f"{k}_at_forcing_phase_deg_vs_omega"] = float(math.degrees(math.atan2(b_, a_)))
    elif case.startswith("jets"):
        e.update(
            kind="blowing/suction jets",
            Re=100,
            Q=0.05,
            slot_width_deg=10.0,
            jet1_deg=90.0,
            jet2_deg=270.0,
        )
        for j in ("jet1", "jet2"):
            _, fl = read_dat(fo_files(run, f"{j}Flux", "surfaceFieldValue.dat"))
            _, mo = read_dat(fo_files(run, f"{j}Mom", "surfaceFieldValue.dat"))
            # phi > 0 out of the fluid = into the cylinder: the flux out of the cylinder is -phi
            e[f"{j}_flux_out_of_cylinder"] = float(-fl[-1, 1])
            e[f"{j}_flux_range"] = [float(-fl[:, 1].max()), float(-fl[:, 1].min())]
            # rho int u (u.n_b) dA with n_b out of the cylinder = -sum(U phi)
            e[f"{j}_momentum_flux"] = [float(-x) for x in mo[-1, 1:4]]
        e["net_flux"] = e["jet1_flux_out_of_cylinder"] + e["jet2_flux_out_of_cylinder"]
        mf = np.array(e["jet1_momentum_flux"]) + np.array(e["jet2_momentum_flux"])
        e["momentum_flux_total"] = mf.tolist()
        e["momentum_flux_note"] = (
            "rho * int u (u.n) dA over jet1 + jet2, n out of the cylinder; forceCoeffs "
            "integrates pressure and viscous stress only (over cylinder + jet1 + jet2); "
            "the jets' reaction on the body is -momentum_flux, so the total "
            "Cd, Cl with the reaction are Cd - 2 mf_x, Cl - 2 mf_y"
        )
        e["mean_Cd_with_jet_reaction"] = e["mean_Cd"] - 2 * mf[0]
        e["mean_Cl_with_jet_reaction"] = e["mean_Cl"] - 2 * mf[1]
        jp = run / "jetProfile.json"
        if jp.is_file():
            e["jet_faces"] = {
                k: {
                    kk: v[kk] for kk in ("faces", "theta_deg", "covered_arc_deg", "flux", "v_n_max")
                }
                for k, v in json.load(open(jp)).items()
                if k.startswith("jet")
            }
        fw = fo_files(run, "forcesWall", "force.dat")
        if fw:
            _, f = read_dat(fw)
            k = f[:, 0] >= t0
            e["mean_Cd_noslip_part_only"] = float(2 * f[k, 1].mean())
            e["mean_Cl_noslip_part_only"] = float(2 * f[k, 2].mean())
    elif forced:
        ratio = float(case.split("_f")[1])
        f = round(0.195 * ratio, 6)
        e.update(
            kind="forced transverse oscillation",
            Re=185,
            A=0.2,
            f=f,
            f_over_f0=ratio,
            f0=0.195,
            ramp="quintic smoothstep over 3 periods (vivsim)",
        )
        e["lift_dominant_frequency"] = e.get("St_fft")
        e["lift_dominant_frequency_over_f"] = (e["St_fft"] / f) if e.get("St_fft") else None
        e["drag_dominant_frequency"] = spectrum_peak(t[w], cd[w])
        tw, om = t[w], 2 * math.pi * f
        A = np.stack([np.sin(om * tw), np.cos(om * tw), np.ones_like(tw)], axis=1)
        a_, b_, _ = np.linalg.lstsq(A, cl[w], rcond=None)[0]
        e["Cl_at_f_amplitude"] = float(math.hypot(a_, b_))
        e["Cl_at_f_phase_deg_vs_y"] = float(math.degrees(math.atan2(b_, a_)))
        e["force_frame_note"] = (
            "whole mesh translates rigidly with the cylinder; forceCoeffs integrates "
            "pressure + viscous stress of the ALE (inertial-frame) solution: the "
            "inertial-frame fluid force, no body inertia"
        )
    e.update(log_info(run, t0))
    e["complete"] = bool(tend >= e["endTime"] - 1.5 * e["dt"])
    if not e["complete"]:
        e["note"] = (
            f"run not finished (t_end {tend:.3f} of {e['endTime']:.0f}): "
            "numbers are from the partial record"
        )
    return case, e


SYNTHETIC = {"St": 0.165, "Cl_amplitude": 0.3, "mean_Cd": 1.35, "mean_Cm": -0.02}


def synthetic_run(folder: Path) -> Path:
    """A run folder named like a rotating case, with forceCoeffs and forces records of
    known statistics (200 time units at dt 0.01)."""
    run = folder / "rotatingRe100_a0.5"
    (run / "system").mkdir(parents=True)
    (run / "system" / "controlDict").write_text("deltaT 0.01;\nendTime 200;\n")
    t = np.arange(0.0, 200.0 + 1e-9, 0.01)
    cl = SYNTHETIC["Cl_amplitude"] * np.sin(2 * math.pi * SYNTHETIC["St"] * t)
    cd = SYNTHETIC["mean_Cd"] + 0.01 * np.cos(4 * math.pi * SYNTHETIC["St"] * t)
    mz = 0.5 * SYNTHETIC["mean_Cm"] * np.ones_like(t)
    coeffs = run / "postProcessing" / "forceCoeffs" / "0"
    coeffs.mkdir(parents=True)
    rows = "\n".join(f"{a:.4f} 0 {b:.8f} {c:.8f} 0 0" for a, b, c in zip(t, cd, cl))
    (coeffs / "coefficient.dat").write_text("# Time Cm Cd Cl Cl(f) Cl(r)\n" + rows + "\n")
    moment = run / "postProcessing" / "forces" / "0"
    moment.mkdir(parents=True)
    rows = "\n".join(f"{a:.4f} (0 0 {m:.8f}) (0 0 0) (0 0 0)" for a, m in zip(t, mz))
    (moment / "moment.dat").write_text("# Time total pressure viscous\n" + rows + "\n")
    return run


def quick(out: Path) -> int:
    """Analyse a synthetic run and check the statistics it recovers (1 % tolerance)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        _, e = analyse(synthetic_run(Path(tmp)))
    got = {"St": e["St_fft"], "Cl_amplitude": e["Cl_amplitude"], "mean_Cd": e["mean_Cd"],
           "mean_Cm": e["mean_Cm"]}  # fmt: skip
    bad = [k for k, v in SYNTHETIC.items() if abs(got[k] - v) > 0.01 * abs(v)]
    for k, v in SYNTHETIC.items():
        print(f"synthetic {k}: set {v:g}, recovered {got[k]:.5g}")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"synthetic": e}, indent=1))
    print("self-check " + ("FAILED: " + ", ".join(bad) if bad else "passed"))
    return 1 if bad else 0


def main(argv: list[str]) -> int:
    out = OUT
    if "--out" in argv:
        i = argv.index("--out")
        out = Path(argv[i + 1])
        del argv[i : i + 2]
    if "--quick" in argv:
        return quick(out if out != OUT else Path("actuation-quick.json"))
    show = "--print" in argv
    runs = [Path(a).absolute() for a in argv if not a.startswith("--")]
    if not runs:
        print(__doc__)
        return 2
    data = json.load(open(out)) if out.is_file() else {}
    data.setdefault(
        "_about",
        {
            "what": "OpenFOAM v1912 (Debian package) reference runs for vivsim's "
            "flow-actuation validation",
            "script": "validation/openfoam/actuation.py",
            "cases": "validation/openfoam/<case>/",
            "units": "D = U = rho = 1, span 1, nu = 1/Re",
            "Cm": "M_z / (0.5 rho U^2 D^2), counter-clockwise positive, about the cylinder axis",
        },
    )
    for r in runs:
        case, e = analyse(r)
        data[case] = e
        if show:
            print(json.dumps(e, indent=1))
        else:
            keys = (
                "window",
                "mean_Cd",
                "mean_Cl",
                "Cl_amplitude",
                "Cl_rms",
                "Cd_rms",
                "St_fft",
                "St_zero_crossings",
                "mean_Cm",
                "steady",
                "wall_time_s",
                "max_Courant_after_t1",
            )
            print(case, {k: e.get(k) for k in keys})
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w") as f:
        json.dump(data, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

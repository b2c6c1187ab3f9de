"""vivsim against OpenFOAM on the oscillating cylinders, now, without regenerating the
report: the forced transverse oscillation (Re 185, A/D 0.2; report section 11's second
table) and the rotary oscillation of a fixed cylinder (Re 100; a row group of section 16's
OpenFOAM table).

    python validation/openfoam/forced_compare.py [--out results/validation/FORCED_OPENFOAM.md]
        [--json results/validation/openfoam_actuation.json] [--quick]

For each f/f_0 that OpenFOAM has been run at (forcedRe185_f<RATIO>, analysed by
actuation.py into the JSON), vivsim runs scenarios/forced-re185.yaml at that ratio on its
default grid to the end of OpenFOAM's window, and both codes' values over that window are
set side by side (vivsim.report.sections_validation: mean C_D, C_L rms, C_L's amplitude at
the forcing frequency and the lift's dominant frequency over f; agreement as the report's,
within CODES_AGREEMENT %). Where OpenFOAM's rotaryOscillationRe100 has been analysed,
scenarios/rotary-oscillation-re100.yaml runs to the end of its window, and both codes'
mean C_D, mean C_L, C_L rms, C_L's amplitude at the forcing frequency, the lift's dominant
frequency and mean C_M are set side by side over that window. --quick: one ratio and the
rotary case on the tiny grid against made-up OpenFOAM entries over t = 0.5-1 (the script's
path only; the numbers mean nothing).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))

import harness  # noqa: E402

from vivsim.report.metrics import CODES_AGREEMENT, codes_agree, halves_rms  # noqa: E402
from vivsim.report.sections_actuation import openfoam_results  # noqa: E402
from vivsim.report.sections_validation import (  # noqa: E402
    FORCED_COMPARED,
    forced_case,
    forced_window_stats,
)
from vivsim.report.tables import fmt, pct  # noqa: E402

SCENARIO = ROOT / "scenarios" / "forced-re185.yaml"
RATIOS = (0.8, 1.0, 1.1, 1.2)
ROTARY = ROOT / "scenarios" / "rotary-oscillation-re100.yaml"
ROTARY_CASE = "rotaryOscillationRe100"
#: the rotary case's compared quantities: label -> OpenFOAM's key (actuation.py)
ROTARY_COMPARED = {"mean C_D": "mean_Cd", "mean C_L": "mean_Cl", "C_L rms": "Cl_rms",
                   "C_L amplitude at f": "Cl_at_forcing_amplitude",
                   "f_L D / U": "St_fft", "mean C_M": "mean_Cm"}  # fmt: skip


def vivsim_values(ratio: float, window: tuple[float, float], folder: Path,
                  quick: bool) -> tuple[dict, float]:  # fmt: skip
    """vivsim's values over OpenFOAM's window at f/f_0 = ratio, and the run's wall time."""
    import vivsim
    from vivsim.scenario import load

    keys = {"structure.motion.y.frequency_ratio": ratio, "time.end": window[1],
            "output.checkpoint_every": 0.0}  # fmt: skip
    if quick:
        keys["fluid.grid"] = dict(harness.QUICK_GRID)
    start = time.perf_counter()
    res = vivsim.run(SCENARIO, folder / f"forced-f{ratio:.2f}.h5", overrides=keys)
    wall = time.perf_counter() - start
    strouhal = load(SCENARIO).scenario.structure.motion.strouhal
    ts = {k: res.timeseries[k] for k in ("t", "cd", "cl")}
    values = forced_window_stats(ts, *window, ratio * strouhal)
    values["halves"] = halves(ts, window)
    return values, wall


def halves(ts: dict, window: tuple[float, float]) -> list[float]:
    """C_L's r.m.s. over each half of the window, as actuation.py's `halves`: whether the
    state is developed (the two agree) or still drifting."""
    return list(halves_rms(ts["t"], ts["cl"], window))


def drift(label: str, mine: list[float], entry: dict) -> str:
    """'label: vivsim a -> b, OpenFOAM c -> d' of the halves' C_L rms (OpenFOAM's where its
    entry has them)."""
    theirs = entry.get("halves", {}).get("Cl_rms")
    text = f"{label}: vivsim {fmt(mine[0])} -> {fmt(mine[1])}"
    return text + (f", OpenFOAM {fmt(theirs[0])} -> {fmt(theirs[1])}" if theirs else "")


def rotary_values(window: tuple[float, float], folder: Path,
                  quick: bool) -> tuple[dict, float]:  # fmt: skip
    """vivsim's rotary oscillation over OpenFOAM's window, and the run's wall time."""
    import math

    import numpy as np

    import vivsim
    from vivsim.post.metrics import dominant_frequency
    from vivsim.scenario import load

    keys = {"time.end": window[1], "output.checkpoint_every": 0.0}
    if quick:
        keys["fluid.grid"] = dict(harness.QUICK_GRID)
    start = time.perf_counter()
    res = vivsim.run(ROTARY, folder / "rotary.h5", overrides=keys)
    wall = time.perf_counter() - start
    f = load(ROTARY).scenario.actuator.command.frequency
    ts = res.timeseries
    w = (ts["t"] >= window[0]) & (ts["t"] <= window[1])
    t, cl = ts["t"][w], ts["cl"][w]
    basis = np.stack([np.sin(2 * math.pi * f * t), np.cos(2 * math.pi * f * t),
                      np.ones_like(t)], axis=1)  # fmt: skip
    a, b, _ = np.linalg.lstsq(basis, cl, rcond=None)[0]
    return {"mean C_D": float(ts["cd"][w].mean()), "mean C_L": float(cl.mean()),
            "C_L rms": float(cl.std()), "C_L amplitude at f": float(math.hypot(a, b)),
            "f_L D / U": dominant_frequency(t, cl), "mean C_M": float(ts["cm"][w].mean()),
            "halves": halves(ts, window)}, wall  # fmt: skip


def compared_rows(key: str, mine: dict, entry: dict, names: dict) -> tuple[list[str], int]:
    """Table rows `| key | quantity | vivsim | OpenFOAM | difference | agree |` of the
    quantities OpenFOAM's entry has, and how many agree."""
    rows, agree = [], 0
    for label, of_key in names.items():
        theirs = entry.get(of_key)
        if theirs is None:
            continue
        d, ok = codes_agree(mine[label], float(theirs))
        agree += ok
        rows.append(f"| {key} | {label} | {fmt(mine[label])} | {fmt(theirs)} | {pct(d)} | "
                    f"{'yes' if ok else 'no'} |")  # fmt: skip
    return rows, agree


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path,
                    default=ROOT / "results" / "validation" / "openfoam_actuation.json")
    ap.add_argument("--out", type=Path, default=None,
                    help="default results/validation/FORCED_OPENFOAM.md")  # fmt: skip
    ap.add_argument("--quick", action="store_true", help=harness.QUICK_HELP)
    a = ap.parse_args(argv)
    out = harness.output_file(a.out, harness.RESULTS / "validation" / "FORCED_OPENFOAM.md",
                              a.quick)  # fmt: skip
    openfoam = openfoam_results(a.json)
    if a.quick:  # a made-up entry: the path through, not a comparison
        openfoam = {forced_case(1.0): {"window": [0.5, 1.0], "mean_Cd": 1.3, "Cl_rms": 0.5,
                                       "Cl_at_f_amplitude": 0.5,
                                       "lift_dominant_frequency_over_f": 1.0},
                    ROTARY_CASE: {"window": [0.5, 1.0], "mean_Cd": 1.3, "mean_Cl": 0.0,
                                  "Cl_rms": 0.5, "St_fft": 0.165}}  # fmt: skip
    rows, walls, agree, drifts = [], [], 0, []
    with tempfile.TemporaryDirectory() as tmp:
        for ratio in RATIOS:
            entry = openfoam.get(forced_case(ratio))
            if entry is None:
                continue
            window = tuple(entry["window"])
            mine, wall = vivsim_values(ratio, window, Path(tmp), a.quick)
            walls.append(f"f/f_0 {ratio:g}: t = {window[0]:g}-{window[1]:g}, vivsim {wall:.0f} s")
            drifts.append(drift(f"f/f_0 {ratio:g}", mine["halves"], entry))
            new, ok = compared_rows(f"{ratio:g}", mine, entry, FORCED_COMPARED)
            rows, agree = rows + new, agree + ok
            print(f"f/f_0 {ratio:g}: vivsim done in {wall:.0f} s", flush=True)
        rotary = openfoam.get(ROTARY_CASE)
        if rotary is not None:
            window = tuple(rotary["window"])
            mine, wall = rotary_values(window, Path(tmp), a.quick)
            rotary_rows, rotary_agree = compared_rows("rotary", mine, rotary, ROTARY_COMPARED)
            rotary_wall = f"t = {window[0]:g}-{window[1]:g}, vivsim {wall:.0f} s"
            print(f"rotary oscillation: vivsim done in {wall:.0f} s", flush=True)
    lines = ["# Oscillating cylinders: vivsim against OpenFOAM", "",
             "## Forced transverse oscillation", "",
             f"`python validation/openfoam/forced_compare.py{' --quick' if a.quick else ''}` "
             f"({time.strftime('%Y-%m-%d')}): Re 185, A/D = 0.2, the prescribed motion of "
             "scenarios/forced-re185.yaml (a 3-period ramp), both codes over OpenFOAM's "
             "window. OpenFOAM v1912 pimpleFoam on the reference mesh translating rigidly "
             "with the cylinder (validation/openfoam/forcedRe185, analysed by actuation.py); "
             "vivsim on its default grid. Report section 11 holds the same table once the "
             "report is regenerated.", ""]  # fmt: skip
    if not rows:
        lines.append("No OpenFOAM run of the forced cases has been analysed yet.")
    else:
        lines += [f"{agree} of {len(rows)} values agree within {CODES_AGREEMENT:g} %.", "",
                  "| f/f_0 | quantity | vivsim | OpenFOAM | difference | within "
                  f"{CODES_AGREEMENT:g} % |", "| --- | --- | --- | --- | --- | --- |", *rows,
                  "", "Windows and vivsim's wall times: " + "; ".join(walls) + ".", "",
                  "C_L rms over the first and the second half of the window (equal when the "
                  "state is developed): " + "; ".join(drifts) + "."]  # fmt: skip
    lines += ["", "## Rotary oscillation of a fixed cylinder", "",
              "Re 100, alpha = 1.0 sin(2 pi 0.165 t) (scenarios/rotary-oscillation-re100.yaml; "
              "OpenFOAM: validation/openfoam/rotaryOscillationRe100, rotatingWallVelocity with "
              "the same Omega(t)), both codes over OpenFOAM's window; C_M counter-clockwise "
              "positive. Report section 16 holds the same comparison once the report is "
              "regenerated.", ""]  # fmt: skip
    if rotary is None:
        lines.append("No OpenFOAM run of the rotary oscillation has been analysed yet.")
    else:
        lines += [f"{rotary_agree} of {len(rotary_rows)} values agree within "
                  f"{CODES_AGREEMENT:g} %.", "",
                  f"| case | quantity | vivsim | OpenFOAM | difference | within "
                  f"{CODES_AGREEMENT:g} % |", "| --- | --- | --- | --- | --- | --- |",
                  *rotary_rows, "", f"Window and vivsim's wall time: {rotary_wall}.", "",
                  "C_L rms over the first and the second half of the window: "
                  + drift("rotary", mine["halves"], rotary) + "."]  # fmt: skip
    harness.write_atomic(out, "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""vivsim against OpenFOAM on the forced transverse oscillation (Re 185, A/D 0.2), now,
without regenerating the report: the same comparison as report section 11's second table.

    python validation/openfoam/forced_compare.py [--out results/validation/FORCED_OPENFOAM.md]
        [--json results/validation/openfoam_actuation.json] [--quick]

For each f/f_0 that OpenFOAM has been run at (forcedRe185_f<RATIO>, analysed by
actuation.py into the JSON), vivsim runs scenarios/forced-re185.yaml at that ratio on its
default grid to the end of OpenFOAM's window, and both codes' values over that window are
set side by side (vivsim.report.sections_validation: mean C_D, C_L rms, C_L's amplitude at
the forcing frequency and the lift's dominant frequency over f; agreement as the report's,
within CODES_AGREEMENT %). --quick: one ratio on the tiny grid against a made-up OpenFOAM
entry over t = 0.5-1 (the script's path only; the numbers mean nothing).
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

from vivsim.report.metrics import CODES_AGREEMENT, codes_agree  # noqa: E402
from vivsim.report.sections_actuation import openfoam_results  # noqa: E402
from vivsim.report.sections_validation import (  # noqa: E402
    FORCED_COMPARED,
    forced_case,
    forced_window_stats,
)
from vivsim.report.tables import fmt, pct  # noqa: E402

SCENARIO = ROOT / "scenarios" / "forced-re185.yaml"
RATIOS = (0.8, 1.0, 1.1, 1.2)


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
    return forced_window_stats(ts, *window, ratio * strouhal), wall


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
                                       "lift_dominant_frequency_over_f": 1.0}}  # fmt: skip
    rows, walls, agree = [], [], 0
    with tempfile.TemporaryDirectory() as tmp:
        for ratio in RATIOS:
            entry = openfoam.get(forced_case(ratio))
            if entry is None:
                continue
            window = tuple(entry["window"])
            mine, wall = vivsim_values(ratio, window, Path(tmp), a.quick)
            walls.append(f"f/f_0 {ratio:g}: t = {window[0]:g}-{window[1]:g}, vivsim {wall:.0f} s")
            for label, key in FORCED_COMPARED.items():
                theirs = entry.get(key)
                if theirs is None:
                    continue
                d, ok = codes_agree(mine[label], float(theirs))
                agree += ok
                rows.append(f"| {ratio:g} | {label} | {fmt(mine[label])} | {fmt(theirs)} | "
                            f"{pct(d)} | {'yes' if ok else 'no'} |")  # fmt: skip
            print(f"f/f_0 {ratio:g}: vivsim done in {wall:.0f} s", flush=True)
    lines = ["# Forced oscillation: vivsim against OpenFOAM", "",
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
                  "", "Windows and vivsim's wall times: " + "; ".join(walls) + "."]  # fmt: skip
    harness.write_atomic(out, "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

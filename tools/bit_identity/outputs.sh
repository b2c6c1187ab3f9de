#!/usr/bin/env bash
# Result files for the bit-identity check of a refactoring: every packaged scenario (short,
# coarse), a 3-point sweep and the quick report's runs, written by the vivsim of a checkout.
#   tools/bit_identity/outputs.sh OUTDIR [VIVSIM]      (run from the checkout to be measured)
# then: python tools/bit_identity/compare.py OUTDIR_BEFORE OUTDIR_AFTER
set -euo pipefail
OUT=$(realpath -m "$1"); V=${2:-.venv/bin/vivsim}
cd "$(dirname "$0")/../.."
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$PWD/.numba_cache}
mkdir -p "$OUT/runs"
COARSE="--set fluid.grid.n_theta=64 --set fluid.grid.n_r=48 --set fluid.grid.r_outer=15"
for s in $($V scenarios | grep -v '^#' | awk '{print $1}'); do
  case $s in
    wake/*|demo) $V run "$s" --out "$OUT/runs/" -q --force --json >> "$OUT/run.jsonl" ;;
    forced-re185|fixed-re150) $V run "$s" --out "$OUT/runs/" -q --force --end 8 $COARSE \
        --json >> "$OUT/run.jsonl" ;;
    paper-free|validation-sweep-base) $V run "$s" --out "$OUT/runs/" -q --force --end 8 \
        $COARSE --set output.fields_every=2 --json >> "$OUT/run.jsonl" ;;
    *) $V run "$s" --out "$OUT/runs/" -q --force --end 8 $COARSE --set controller.start=4 \
        --set uncertainty.start=5 --set output.fields_every=2 --json >> "$OUT/run.jsonl" ;;
  esac
done
$V run paper-free --out "$OUT/runs/default-grid.h5" -q --force --end 2 \
  --set output.fields_every=1 --json >> "$OUT/run.jsonl"
$V run wake/wake-smc --out "$OUT/runs/wake-policy.h5" -q --force --set controller.kind=policy \
  --set controller.policy.file=examples/ppo_policy.npz --json >> "$OUT/run.jsonl"
$V sweep --ur 4:6:1 --end 15 $COARSE --jobs 2 --out "$OUT/sweep" -q > "$OUT/sweep.txt"
$V report --quick --out "$OUT/report" -q --jobs 2 > "$OUT/report.txt" 2>&1 \
  || echo "report exit $?" >> "$OUT/report.txt"

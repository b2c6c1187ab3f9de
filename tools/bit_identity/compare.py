"""Compare every HDF5 result under two folders bit for bit: every dataset's bytes and every
summary attribute but the wall time. Exit 1 on any difference.

    python tools/bit_identity/compare.py BEFORE AFTER
"""

import sys
from pathlib import Path

import h5py
import numpy as np

SKIP_ATTRS = {"wall_time_s"}


def datasets(h5: h5py.File) -> dict:
    out = {}
    h5.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def differences(a: Path, b: Path) -> list[str]:
    if not b.exists():
        return ["missing"]
    with h5py.File(a) as fa, h5py.File(b) as fb:
        da, db = datasets(fa), datasets(fb)
        if set(da) != set(db):
            return [f"datasets {sorted(set(da) ^ set(db))}"]
        bad = [k for k in da if np.asarray(da[k]).shape != np.asarray(db[k]).shape
               or np.asarray(da[k]).tobytes() != np.asarray(db[k]).tobytes()]
        sa = dict(fa["summary"].attrs) if "summary" in fa else {}
        sb = dict(fb["summary"].attrs) if "summary" in fb else {}
        bad += [f"summary {k}" for k in sa if k not in SKIP_ATTRS and
                (k not in sb or np.asarray(sa[k]).tobytes() != np.asarray(sb[k]).tobytes())]
    return bad


def main(before: Path, after: Path) -> int:
    files = sorted(p.relative_to(before) for p in before.rglob("*.h5"))
    bad = 0
    for rel in files:
        for what in differences(before / rel, after / rel):
            print(f"DIFFERS {rel}: {what}")
            bad += 1
    print(f"{len(files)} files compared, {bad} differences")
    return 1 if bad or not files else 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]), Path(sys.argv[2])))

"""Wake-oscillator calibration files: the coefficients `vivsim calibrate` fitted.

A file is YAML with a `coefficients` mapping (keys of `fluid.wake`) beside the fit's
provenance and its Navier-Stokes targets (vivsim.calibration writes it). `fluid.wake.
calibration` names one: a path (relative to the working directory) or a packaged name
(`PACKAGED`, in vivsim/data/calibrations/).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml

#: packaged calibrations: name -> file in vivsim/data/calibrations/
PACKAGED = {"paper-re150": "paper-re150.yaml"}

#: the coefficients a calibration may set (keys of fluid.wake)
CALIBRATED_KEYS = ("epsilon", "A", "cl0", "strouhal", "cd0", "added_mass_coefficient", "stall",
                   "A_exponent", "epsilon_exponent", "reference_reduced_velocity",
                   "coupling_by_ur")  # fmt: skip
#: the calibrated keys that are tables, {name: [numbers]}, not numbers
TABLE_KEYS = {"coupling_by_ur": ("ur", "A")}


def calibration_path(name: str) -> Path:
    """The file `name` means: a packaged calibration, else a path."""
    if name in PACKAGED:
        return Path(str(resources.files("vivsim") / "data" / "calibrations" / PACKAGED[name]))
    return Path(name)


def read_calibration(name: str) -> dict:
    """The whole calibration document; ValueError (one line) if it is not one."""
    path = calibration_path(name)
    allowed = f"a calibration file of `vivsim calibrate` or one of: {', '.join(PACKAGED)}"
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        raise ValueError(f"'{name}' cannot be read; allowed: {allowed}") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError:
        raise ValueError(f"'{name}' is not YAML; allowed: {allowed}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("coefficients"), dict):
        raise ValueError(f"'{name}' has no 'coefficients' mapping; allowed: {allowed}")
    return doc


def calibration_coefficients(name: str) -> dict:
    """The `fluid.wake` values a calibration sets (unknown keys are an error)."""
    coefficients = read_calibration(name)["coefficients"]
    unknown = sorted(set(coefficients) - set(CALIBRATED_KEYS))
    if unknown:
        raise ValueError(
            f"'{name}': unknown coefficient {unknown[0]!r}; allowed: {', '.join(CALIBRATED_KEYS)}"
        )
    tables = {k: coefficients[k] for k in TABLE_KEYS if k in coefficients}
    numbers = {k: v for k, v in coefficients.items() if k not in tables}
    bad = [k for k, v in numbers.items() if not _is_number(v)]
    for key, table in tables.items():
        if not isinstance(table, dict) or any(
            not isinstance(table.get(c), list) or not all(_is_number(v) for v in table[c])
            for c in TABLE_KEYS[key]
        ):
            raise ValueError(f"'{name}': coefficient {key!r} is not a table "
                             f"{{{', '.join(f'{c}: [numbers]' for c in TABLE_KEYS[key])}}}")
    if bad:
        raise ValueError(f"'{name}': coefficient {bad[0]!r} is not a number")
    return {**{k: float(v) for k, v in numbers.items()}, **tables}


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)

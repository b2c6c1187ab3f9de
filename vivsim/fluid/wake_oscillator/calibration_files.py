"""Wake-oscillator calibration files: the coefficients `vivsim calibrate` fitted.

A file is YAML with a `coefficients` mapping (keys of `fluid.wake`) beside the fit's
provenance and its Navier-Stokes targets (vivsim.calibration writes it). `fluid.wake.
calibration` names one: a path (relative to the working directory) or a packaged name
(`PACKAGED`, in vivsim/data/calibrations/); `auto` (the default) picks the packaged one
whose `validity` covers the scenario's Re, m* and dof (`pick_packaged`), and null keeps
the generic coefficients of Facchinetti et al. (2004).

`validity` states where a calibration holds: `reynolds`, `mass_ratio` and
`reduced_velocity` as [low, high] and `dof` as a list. A file without it (an older one)
holds at its targets' Re and m* (within VALIDITY_TOLERANCE), dof and fitted Ur range.
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

import yaml

#: packaged calibrations: name -> file in vivsim/data/calibrations/
PACKAGED = {"paper-re150": "paper-re150.yaml"}
#: `fluid.wake.calibration: auto`: the packaged calibration that covers the scenario
AUTO = "auto"
#: a file without `validity` holds at its targets' Re and m* within this fraction
VALIDITY_TOLERANCE = 0.01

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
        doc = _parsed(text)
    except yaml.YAMLError:
        raise ValueError(f"'{name}' is not YAML; allowed: {allowed}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("coefficients"), dict):
        raise ValueError(f"'{name}' has no 'coefficients' mapping; allowed: {allowed}")
    return copy.deepcopy(doc)


@functools.lru_cache(maxsize=16)
def _parsed(text: str):
    """The YAML document of a calibration file's text, parsed once per text: every scenario
    that `auto` resolves reads the packaged files (thousands of lines of fit data), and
    parsing them each time cost a tenth of a second per scenario (the caller copies)."""
    return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))  # noqa: S506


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


@dataclass(frozen=True)
class Validity:
    """Where a calibration holds: Re, m* and Ur as (low, high), and the dof it was fitted for."""

    reynolds: tuple[float, float]
    mass_ratio: tuple[float, float]
    dof: tuple[str, ...]
    reduced_velocity: tuple[float, float]

    def outside(self, reynolds: float, mass_ratio: float, dof, reduced_velocity: float
                ) -> list[str]:  # fmt: skip
        """What of a scenario lies outside: 'Re 100', 'm* 5', 'dof [y]', 'Ur 12' (none: [])."""
        found = [f"{label} {value:.4g}" for label, value, (lo, hi) in (
            ("Re", reynolds, self.reynolds), ("m*", mass_ratio, self.mass_ratio),
            ("Ur", reduced_velocity, self.reduced_velocity)) if not lo <= value <= hi]
        if tuple(dof) != self.dof:
            found.insert(2, f"dof [{', '.join(dof)}]")
        return found

    def covers(self, reynolds: float, mass_ratio: float, dof) -> bool:
        """Whether `auto` may pick it: Re, m* and dof inside (Ur is warned about, not picked on)."""
        return not self.outside(reynolds, mass_ratio, dof, self.reduced_velocity[0])

    def describe(self) -> str:
        """'Re 148.5-151.5, m* 2-2.56, dof [x, y], Ur 3-9'."""
        def span(lo, hi):
            return f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"

        return (f"Re {span(*self.reynolds)}, m* {span(*self.mass_ratio)}, dof "
                f"[{', '.join(self.dof)}], Ur {span(*self.reduced_velocity)}")


def validity(name: str) -> Validity:
    """The calibration's `validity`, else its targets' (module docstring); ValueError (one
    line) for a malformed one."""
    doc = read_calibration(name)
    given, targets = doc.get("validity"), doc.get("targets")
    try:
        given = validity_of_targets(targets) if given is None else given
        ranges = {k: _pair(given[k]) for k in ("reynolds", "mass_ratio", "reduced_velocity")}
        dof = given["dof"]
        if not isinstance(dof, list) or not all(a in ("x", "y") for a in dof):
            raise ValueError
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"'{name}': its 'validity' (or, without one, its 'targets') does not "
                         "give reynolds, mass_ratio, reduced_velocity as [low, high] and dof "
                         "as a list of x, y") from None  # fmt: skip
    return Validity(dof=tuple(dof), **ranges)


def validity_of_targets(targets: dict) -> dict:
    """The `validity` of a fit to these targets (what `vivsim calibrate` writes): its Re
    and m* within VALIDITY_TOLERANCE, its dof and its fitted Ur range."""
    def within(value: float) -> list[float]:
        return [value * (1 - VALIDITY_TOLERANCE), value * (1 + VALIDITY_TOLERANCE)]

    return {"reynolds": within(targets["reynolds"]), "mass_ratio": within(targets["mass_ratio"]),
            "dof": list(targets["dof"]),
            "reduced_velocity": [min(targets["ur"]), max(targets["ur"])]}  # fmt: skip


def _pair(value) -> tuple[float, float]:
    if not (isinstance(value, list) and len(value) == 2 and all(_is_number(v) for v in value)
            and all(math.isfinite(v) for v in value) and value[0] <= value[1]):  # fmt: skip
        raise ValueError
    return float(value[0]), float(value[1])


def pick_packaged(reynolds: float, mass_ratio: float, dof) -> str | None:
    """`auto`: the first packaged calibration whose validity covers Re, m* and dof (None:
    none does, or the cylinder is fixed or forced, dof [])."""
    if not dof or not math.isfinite(mass_ratio):
        return None
    return next((n for n in PACKAGED if _packaged_validity(n).covers(reynolds, mass_ratio, dof)),
                None)  # fmt: skip


@cache
def _packaged_validity(name: str) -> Validity:
    """A packaged calibration's validity, read once (a scenario is validated many times)."""
    return validity(name)


def calibrate_command(reynolds: float, mass_ratio: float, dof, reduced_velocity: float,
                      fitted: tuple[float, float] = (3.0, 9.0)) -> str:  # fmt: skip
    """The `vivsim calibrate` command that fits this cylinder, its Ur inside the sweep."""
    ur = reduced_velocity if math.isfinite(reduced_velocity) else fitted[0]
    lo, hi = min(fitted[0], math.floor(ur)), max(fitted[1], math.ceil(ur))
    return (f"vivsim calibrate --reynolds {reynolds:g} --mass-ratio {mass_ratio:.4g} --dof "
            f"{','.join(dof)} --ur {lo:g}:{hi:g}")

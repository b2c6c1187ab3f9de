"""The fluid models: one module each, whose `ENTRY` (vivsim.fluid.base.FluidEntry) says
what the scenario, the builder and the cost estimate need to know of it.

A new model is a module with its parameter model, its class and its ENTRY, plus one line
here. The first is the default of `fluid.model`.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

MODULES = (
    "vivsim.fluid.navier_stokes",
    "vivsim.fluid.wake_oscillator",
)


@lru_cache(maxsize=1)
def entries() -> dict:
    """name -> FluidEntry, in the order of MODULES."""
    found = [importlib.import_module(m).ENTRY for m in MODULES]
    flat = [e.name for e in found if e.section is None]
    if len(flat) > 1:
        raise RuntimeError(f"fluid models {flat} both put their keys at fluid's own level")
    return {e.name: e for e in found}


def entry(name: str):
    """The registry entry of `fluid.model: name` (ValueError naming the allowed ones)."""
    models = entries()
    if name not in models:
        raise ValueError(f"fluid.model: {name!r}; allowed: {', '.join(models)}")
    return models[name]


def names() -> tuple[str, ...]:
    return tuple(entries())

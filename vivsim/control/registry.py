"""The controller kinds: one module each (or a family in one), whose `ENTRIES`
(vivsim.control.base.ControllerEntry) build them from the scenario's `controller`
section and add their keys to it; plug-ins (vivsim.control.plugins) come on top.

A new controller is a module with its class and its ENTRIES, plus one line here.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

MODULES = (
    "vivsim.control.smc",
    "vivsim.control.nn",
    "vivsim.control.classical",
    "vivsim.control.external",
    "vivsim.control.policy",
    "vivsim.control.fmu",
)


@lru_cache(maxsize=1)
def entries() -> dict:
    """kind -> ControllerEntry, in the order of MODULES."""
    found = {}
    for module in MODULES:
        for e in importlib.import_module(module).ENTRIES:
            if e.kind in found or e.kind == "none":
                raise RuntimeError(f"controller kind {e.kind!r} is registered twice")
            found[e.kind] = e
    return found


def kinds() -> tuple[str, ...]:
    """The built-in `controller.kind` values; 'none' is free vibration (nothing is built)."""
    return ("none", *entries())


def keys() -> dict:
    """The `controller` keys the kinds add, name -> (type, Field), each once."""
    out: dict = {}
    for e in entries().values():
        for name, spec in e.keys.items():
            if name in out and out[name] is not spec:
                raise RuntimeError(f"controller key {name!r} is declared by two kinds")
            out[name] = spec
    return out


def build(c, plant):
    """The controller a `controller` section describes on the nominal plant (None for
    'none'); a plug-in kind through its factory."""
    if c.kind == "none":
        return None
    entry = entries().get(c.kind)
    if entry is not None:
        return entry.build(c, plant)
    from vivsim.control.plugins import build_plugin

    return build_plugin(c, plant)


#: what a plug-in kind may drive: its output is the actuator's command
ANY_ACTUATOR = ("force", "rotation", "jets")


def actuators_of(kind: str) -> tuple[str, ...]:
    """The actuator kinds a controller kind can drive (a plug-in: any)."""
    entry = entries().get(kind)
    return ANY_ACTUATOR if entry is None else entry.actuators


def takes_gain(kind: str) -> bool:
    """Whether a kind's output may be a force that actuator.gain turns into the command
    (a plug-in's output is the command)."""
    entry = entries().get(kind)
    return entry is not None and entry.takes_gain


def designed_in_force(c) -> bool:
    """Whether the section's law is a force designed on the nominal plant."""
    entry = entries().get(c.kind)
    return entry is not None and entry.designed_in_force(c)

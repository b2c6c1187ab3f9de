"""The bodies: one module each, whose `ENTRY` (vivsim.body.base.BodyEntry) says which
`structure` section it is and builds it. The first entry that selects a section is used.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

MODULES = (
    "vivsim.body.motion",
    "vivsim.body.spring",
)


@lru_cache(maxsize=1)
def entries() -> tuple:
    return tuple(importlib.import_module(m).ENTRY for m in MODULES)


def entry_for(structure):
    """The entry of the body a `structure` section describes."""
    return next(e for e in entries() if e.selects(structure))

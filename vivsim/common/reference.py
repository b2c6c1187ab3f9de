"""Reference data (paper and literature values with citations), shipped inside the package."""

from __future__ import annotations

from functools import lru_cache
from importlib import resources

import yaml


@lru_cache(maxsize=1)
def load_reference() -> dict:
    text = resources.files("vivsim").joinpath("data/reference.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)

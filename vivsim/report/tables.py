"""Report tables: one object, written as Markdown (in REPORT.md) and CSV (beside it)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from vivsim.batch.sweep import write_csv


def fmt(value, digits: int = 4) -> str:
    """A number for a Markdown cell: 'n/a' for NaN/None, scientific for very small/large."""
    if value is None:
        return "n/a"
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    v = float(value)
    if not math.isfinite(v):
        return "n/a"
    if v != 0 and (abs(v) < 1e-2 or abs(v) >= 1e5):
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}"


def pct(value: float, digits: int = 1) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value:+.{digits}f} %"


@dataclass
class Table:
    """Rows of named values; `columns` maps each CSV key to its Markdown header."""

    stem: str
    title: str
    columns: dict[str, str]
    rows: list[dict] = field(default_factory=list)

    def add(self, **row) -> None:
        unknown = set(row) - set(self.columns)
        if unknown:  # a typo would silently drop a column
            raise KeyError(f"table {self.stem}: unknown columns {sorted(unknown)}")
        self.rows.append(row)

    def markdown(self) -> str:
        keys = list(self.columns)
        lines = ["| " + " | ".join(self.columns[k] for k in keys) + " |",
                 "|" + "|".join(" --- " for _ in keys) + "|"]  # fmt: skip
        for row in self.rows:
            # a cell not given is blank; a value given as None or NaN is 'n/a'
            lines.append("| " + " | ".join(fmt(row[k]) if k in row else "" for k in keys) + " |")
        return "\n".join(lines)

    def write_csv(self, out_dir: Path) -> Path:
        rows = [{k: _csv_value(row.get(k)) for k in self.columns} for row in self.rows]
        if not rows:
            rows = [{k: "" for k in self.columns}]
        return write_csv(rows, Path(out_dir) / f"{self.stem}.csv")


def _csv_value(v):
    if v is None:
        return ""
    if isinstance(v, float) and not math.isfinite(v):
        return "nan"
    return v

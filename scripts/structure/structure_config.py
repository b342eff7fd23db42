"""Checked values of a vehicle file's ``structure:`` mapping.

Numbers and required keys with one-line errors naming the field, its value and the fix, the
``source`` of the modes (the stick model or an imported FE file) and the rigid-body tolerance;
shared by the stick model, thrust softening, the FE import and the structural stage.
"""

from __future__ import annotations

import math
from typing import Any


def checked_number(where: str, value: Any, fix: str, *, positive: bool = True) -> float:
    """Return ``value`` as a finite float (> 0 if ``positive``) or raise a one-line ValueError."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{where} = {value!r}: must be a number; {fix}") from None
    if not math.isfinite(v):
        raise ValueError(f"{where} = {value!r}: must be finite; {fix}")
    if positive and v <= 0:
        raise ValueError(f"{where} = {value!r}: must be > 0; {fix}")
    return v


def required_key(entry: dict, key: str, where: str, fix: str) -> Any:
    if not isinstance(entry, dict):
        raise ValueError(f"{where} = {entry!r}: must be a mapping; {fix}")
    if key not in entry:
        raise ValueError(f"{where}.{key} is missing: {fix}")
    return entry[key]


SOURCES: tuple[str, ...] = ("beam", "nastran_punch", "neutral")


LENGTH_UNITS: dict[str, float] = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "in": 0.0254, "ft": 0.3048}
MASS_UNITS: dict[str, float] = {
    "kg": 1.0,
    "t": 1e3,
    "Mg": 1e3,
    "g": 1e-3,
    "slug": 14.5939029,
    "slinch": 175.126836,
}


def unit_factor(table: dict[str, float], unit: Any, field: str) -> float:
    if unit not in table:
        raise ValueError(f"{field} = {unit!r}: unknown unit; use one of {', '.join(table)}")
    return table[unit]


def structure_source(structure: dict) -> str:
    """The ``structure.source`` of a vehicle file (``beam`` by default), checked."""
    src = structure.get("source", "beam") if isinstance(structure, dict) else "beam"
    if src not in SOURCES:
        raise ValueError(
            f"structure.source = {src!r}: unknown source; use one of {', '.join(SOURCES)}"
        )
    return str(src)


def rigid_tolerance_of(structure: dict) -> float:
    """``structure.rigid_tolerance_hz`` (default 0.05 Hz), checked."""
    v = structure.get("rigid_tolerance_hz") if isinstance(structure, dict) else None
    if v is None:
        return 0.05
    return checked_number(
        "structure.rigid_tolerance_hz", v, "give a frequency in Hz below the first elastic mode"
    )

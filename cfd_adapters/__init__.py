"""CFD back-ends behind one contract (see ``cfd_adapters.contract``).

Built-in adapters are listed in ``BUILTIN``; third-party ones are found through the entry-point
group ``lv_aeroelastic.cfd_adapters`` or given as a ``module:Class`` path in the configuration.
This package never imports ``scripts``.
"""

from __future__ import annotations

import importlib
from importlib.metadata import entry_points

from cfd_adapters.contract import (
    CFDAdapter,
    FlightCondition,
    PrescribedMotion,
    SteadySolution,
    SurfaceMesh,
    UnsteadySolution,
)

ENTRY_POINT_GROUP = "lv_aeroelastic.cfd_adapters"

BUILTIN = {
    "surrogate": "cfd_adapters.surrogate:SurrogateAdapter",
    "su2": "cfd_adapters.su2:SU2Adapter",
}

__all__ = [
    "BUILTIN",
    "CFDAdapter",
    "FlightCondition",
    "PrescribedMotion",
    "SteadySolution",
    "SurfaceMesh",
    "UnsteadySolution",
    "adapter_class",
    "make_adapter",
]


def _load(path: str):
    module, _, cls = path.partition(":")
    if not cls:
        raise ValueError(f"cfd.adapter = {path!r}: give a registered name or 'module:Class'")
    try:
        return getattr(importlib.import_module(module), cls)
    except (ImportError, AttributeError) as exc:
        raise ValueError(
            f"cfd.adapter = {path!r}: cannot import it ({type(exc).__name__}: {exc}); give "
            "module:Class of an importable module (on PYTHONPATH)"
        ) from None


def adapter_class(name: str) -> type[CFDAdapter]:
    """The adapter class registered under ``name`` (built-in, entry point, or module:Class)."""
    if name in BUILTIN:
        return _load(BUILTIN[name])
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name == name:
            return ep.load()
    if ":" in name:
        cls = _load(name)
    else:
        known = sorted(BUILTIN) + sorted(ep.name for ep in entry_points(group=ENTRY_POINT_GROUP))
        raise ValueError(
            f"cfd.adapter = {name!r}: unknown adapter; use one of {known} or a 'module:Class' path"
        )
    if not (isinstance(cls, type) and issubclass(cls, CFDAdapter)):
        raise ValueError(f"cfd.adapter = {name!r}: {cls!r} is not a CFDAdapter subclass")
    return cls


def make_adapter(name: str, options: dict | None = None) -> CFDAdapter:
    """Instantiate the adapter ``name`` with its options (the ``cfd.<name>`` mapping)."""
    return adapter_class(name)(**(options or {}))

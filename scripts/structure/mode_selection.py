"""The modes of the stability analysis: the paper's strain-energy criterion, its table and
the ``selection:`` configuration.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import numpy as np

from scripts.structure.modal_data import FEModes, Modes


def selection_status(
    fe: FEModes,
    n_modes: int | None = None,
    strain_energy_threshold: float = 0.2,
    max_frequency_hz: float | None = None,
    include: list[str] | None = None,
) -> list[str]:
    """Per mode: "selected" or the reason it is dropped (the criterion of :func:`select_modes`).

    With ``n_modes=None`` every qualifying mode "passes the criterion" (nothing is selected yet).
    """
    ids = [str(i) for i in fe.mode_id]
    if include:
        unknown = [i for i in include if i not in ids]
        if unknown:
            raise ValueError(
                f"selection.include = {list(include)!r}: unknown mode ids {unknown}; "
                f"choose from {ids}"
            )
        wanted = set(include)
        return ["selected" if i in wanted else "not in selection.include" for i in ids]
    out: list[str] = []
    count = 0
    for j in range(fe.n_modes):
        f = float(fe.frequency_hz[j])
        se = float(fe.strain_energy_external_fraction[j])
        if fe.kind[j] != "bending":
            out.append(f"{fe.kind[j]} mode")
        elif se <= strain_energy_threshold:
            out.append(f"external strain energy <= {100 * strain_energy_threshold:.0f} %")
        elif max_frequency_hz is not None and f > max_frequency_hz:
            out.append(f"f > max_frequency_hz = {max_frequency_hz:g}")
        elif n_modes is not None and count >= n_modes:
            out.append(f"beyond the first n_modes = {n_modes}")
        else:
            # without a mode count this only says the criterion passes (fe_modes.log)
            out.append("selected" if n_modes is not None else "passes the criterion")
            count += 1
    return out


def select_modes(
    fe: FEModes,
    n_modes: int,
    strain_energy_threshold: float = 0.2,
    max_frequency_hz: float | None = None,
    include: list[str] | None = None,
) -> Modes:
    """Select the modes of the stability analysis (the paper's strain-energy criterion).

    Axial and torsion modes are dropped by their classification; bending modes are kept if
    their external strain-energy fraction exceeds ``strain_energy_threshold`` and
    ``f <= max_frequency_hz``; the first ``n_modes`` by frequency are taken. An explicit
    ``include`` list of mode ids overrides all of this (``n_modes`` is then not enforced).

    Parameters
    ----------
    fe : FEModes
    n_modes : int
    strain_energy_threshold : float
    max_frequency_hz : float or None
    include : list of str or None

    Returns
    -------
    Modes
        The selected subset, in frequency order.

    Raises
    ------
    ValueError
        Unknown ids in ``include``, or fewer than ``n_modes`` qualifying modes.
    """
    if not include:
        if not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
            raise ValueError(f"selection.n_modes = {n_modes!r}: must be a positive integer")
    status = selection_status(
        fe, None if include else n_modes, strain_energy_threshold, max_frequency_hz, include
    )
    idx = np.flatnonzero(np.asarray(status) == "selected")
    if not include and idx.size < n_modes:
        raise ValueError(
            f"selection.n_modes = {n_modes}: only {idx.size} bending modes have more than "
            f"{100 * strain_energy_threshold:g} % external strain energy"
            + (f" and f <= {max_frequency_hz:g} Hz" if max_frequency_hz is not None else "")
            + " among the computed modes; lower n_modes, lower strain_energy_threshold, raise "
            "max_frequency_hz or list the modes in selection.include"
        )
    sub = fe.subset(idx)
    return Modes(**{f.name: getattr(sub, f.name) for f in fields(sub)})


def format_strain_energy_table(
    fe: FEModes,
    n_modes: int | None = None,
    strain_energy_threshold: float = 0.2,
    max_frequency_hz: float | None = None,
    include: list[str] | None = None,
    max_rows: int | None = 40,
) -> str:
    """Plain-text table of the elastic modes and the selection.

    Columns: id, f [Hz] (the frequency the analysis uses; with thrust also f0, unloaded, and
    f_T, softened), kind, plane, external strain energy %, kinetic-energy split (axial /
    torsion / pitch / yaw %) and "selected" or the reason the mode is dropped. Arguments as
    :func:`select_modes`; ``max_rows`` limits the rows (at least up to the last selected mode),
    ``None`` prints every mode.
    """
    status = selection_status(fe, n_modes, strain_energy_threshold, max_frequency_hz, include)
    n_rows = fe.n_modes
    if max_rows is not None:
        sel = np.flatnonzero(np.asarray(status) == "selected")
        n_rows = min(fe.n_modes, max(max_rows, int(sel[-1]) + 1 if sel.size else 0))
    soft = bool(np.any(np.isfinite(fe.frequency_softened_hz)))
    extra = f" {'f0 [Hz]':>9} {'f_T [Hz]':>9}" if soft else ""
    head = (
        f"{'id':<14} {'f [Hz]':>9}{extra} {'kind':<8} {'plane':<6} {'ext SE %':>8} "
        f"{'KE ax/tor/pit/yaw %':>21}  status"
    )
    lines = [head, "-" * len(head)]
    for j in range(n_rows):
        ke = "/".join(f"{100 * v:.0f}" for v in fe.kinetic_energy_fraction[j])
        fx = (
            f" {fe.frequency_unloaded_hz[j]:>9.3f} {fe.frequency_softened_hz[j]:>9.3f}"
            if soft
            else ""
        )
        lines.append(
            f"{fe.mode_id[j]:<14} {fe.frequency_hz[j]:>9.3f}{fx} {fe.kind[j]:<8} "
            f"{fe.plane[j]:<6} "
            f"{100 * fe.strain_energy_external_fraction[j]:>8.1f} {ke:>21}  {status[j]}"
        )
    if n_rows < fe.n_modes:
        lines.append(
            f"... {fe.n_modes - n_rows} more modes up to {fe.frequency_hz[-1]:.4g} Hz not shown"
        )
    return "\n".join(lines)


def selection_kwargs(selection: dict | None) -> dict[str, Any]:
    """Keyword arguments of :func:`select_modes` from a ``selection`` config mapping."""
    s = dict(selection or {})
    mf = s.get("max_frequency_hz")
    inc = s.get("include")
    return {
        "n_modes": int(s["n_modes"]) if s.get("n_modes") is not None else None,
        "strain_energy_threshold": float(s.get("strain_energy_threshold", 0.2)),
        "max_frequency_hz": None if mf is None else float(mf),
        "include": None if not inc else [str(i) for i in inc],
    }

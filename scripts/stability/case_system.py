"""The aeroelastic system of one case: F(s) = s^2 M + s C + K - q_D E(s) on its mode subset.

A case is a CFD point (its GAF) plus what changes nothing in the flow: density, speed read in
reduced frequency, natural-frequency scaling, mode subset, structural damping (the reuse map of
DESIGN.md: such variants rerun only the stability stage).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scripts.common.artefacts import GAF
from scripts.stability.flutter import Pole, TabulatedGAF, g_method, g_method_many


@dataclass(frozen=True)
class Variant:
    """What a case changes that leaves the flow alone (so it reuses the CFD and the GAF).

    ``modes``: "all", "pitch" or "yaw" (the modes of one plane: the paper's in-plane case is
    "pitch", the wind plane x-z), or a space-separated list of mode ids. ``frequency_scale``
    multiplies every natural frequency. ``structural_damping_ratio`` is a viscous modal damping
    ratio. ``rescale_speed``: read the GAF in reduced frequency k = omega L / V at a speed other
    than the CFD's (inviscid flow at the same Mach number and incidence: E(i omega; V) =
    E(i omega V0 / V; V0)).
    """

    density_kg_m3: float
    speed_m_s: float
    frequency_scale: float = 1.0
    modes: str = "all"
    structural_damping_ratio: float = 0.0
    rescale_speed: bool = False

    @classmethod
    def from_params(cls, p: dict) -> Variant:
        v = cls(
            density_kg_m3=float(p["density_kg_m3"]),
            speed_m_s=float(p["speed_m_s"]),
            frequency_scale=float(p.get("frequency_scale", 1.0)),
            modes=str(p.get("modes", "all") or "all"),
            structural_damping_ratio=float(p.get("structural_damping_ratio", 0.0)),
            rescale_speed=bool(p.get("rescale_speed", False)),
        )
        for name in ("density_kg_m3", "speed_m_s", "frequency_scale"):
            x = getattr(v, name)
            if not (math.isfinite(x) and x > 0):
                raise ValueError(f"case {name} = {x!r}: must be a positive number")
        if not 0.0 <= v.structural_damping_ratio < 1.0:
            raise ValueError(
                f"case structural_damping_ratio = {v.structural_damping_ratio!r}: give a ratio "
                "in [0, 1)"
            )
        return v

    def mode_indices(self, mode_ids, planes) -> list[int]:
        if self.modes == "all":
            return list(range(len(mode_ids)))
        if self.modes in ("pitch", "yaw"):
            return [i for i, p in enumerate(planes) if p == self.modes]
        wanted = self.modes.split()
        unknown = [m for m in wanted if m not in list(mode_ids)]
        if unknown:
            raise ValueError(
                f"case modes = {self.modes!r}: unknown ids {unknown}; use 'all', 'pitch', 'yaw' "
                f"or ids among {list(mode_ids)}"
            )
        return [list(mode_ids).index(m) for m in wanted]


def modal_matrices(modal_mass: np.ndarray, omega_rad_s: np.ndarray):
    """Diagonal modal mass and stiffness, K = diag(omega^2 m)."""
    m = np.asarray(modal_mass, dtype=float)
    return np.diag(m), np.diag(np.asarray(omega_rad_s, dtype=float) ** 2 * m)


def rescale_gaf_speed(gaf: GAF, speed_m_s: float) -> GAF:
    """The GAF at another speed, read in reduced frequency: omega grid scaled by V / V0."""
    f = speed_m_s / gaf.speed_m_s
    return GAF(
        gaf.mode_ids,
        gaf.omega_rad_s * f,
        gaf.E,
        gaf.reference_length_m,
        speed_m_s,
        {**gaf.flight, "speed_m_s": speed_m_s},
        gaf.adapter,
        gaf.band_omega_max_rad_s * f,
        gaf.pulse_floor,
        gaf.decay,
        gaf.E_uncertainty,
    )


@dataclass
class CaseSystem:
    """F(s) = s^2 M + s C + K - q_D E(s) of one case, on its mode subset."""

    mode_ids: list[str]
    planes: list[str]
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    omega_rad_s: np.ndarray
    q_dyn_pa: float
    gaf: GAF
    tabulated: TabulatedGAF


def case_system(gaf: GAF, mode_ids, planes, modal_mass, omega_rad_s, variant: Variant):
    """Assemble the case's matrices from the structural modes, the GAF and the variant."""
    if list(gaf.mode_ids) != list(mode_ids):
        raise ValueError(
            f"GAF modes {list(gaf.mode_ids)} differ from the structural modes {list(mode_ids)}; "
            "rerun the GAF for this mode set"
        )
    if not math.isclose(gaf.speed_m_s, variant.speed_m_s, rel_tol=1e-9):
        if not variant.rescale_speed:
            raise ValueError(
                f"case speed {variant.speed_m_s} m/s differs from the GAF's {gaf.speed_m_s} m/s; "
                "give the case its own CFD point or set rescale_speed (inviscid flow)"
            )
        gaf = rescale_gaf_speed(gaf, variant.speed_m_s)
    idx = variant.mode_indices(mode_ids, planes)
    if not idx:
        raise ValueError(f"case modes = {variant.modes!r}: selects no mode")
    m = np.asarray(modal_mass, dtype=float)[idx]
    w = np.asarray(omega_rad_s, dtype=float)[idx] * variant.frequency_scale
    M, K = modal_matrices(m, w)
    C = np.diag(2.0 * variant.structural_damping_ratio * w * m)
    sub = GAF(
        np.asarray(mode_ids)[idx],
        gaf.omega_rad_s,
        gaf.E[:, idx][:, :, idx],
        gaf.reference_length_m,
        gaf.speed_m_s,
        gaf.flight,
        gaf.adapter,
        gaf.band_omega_max_rad_s,
        None,
        None,
        gaf.uncertainty_subset(idx),
    )
    q_dyn = 0.5 * variant.density_kg_m3 * variant.speed_m_s**2
    return CaseSystem(
        [str(mode_ids[i]) for i in idx],
        [str(planes[i]) for i in idx],
        M,
        C,
        K,
        w,
        q_dyn,
        sub,
        TabulatedGAF(sub.omega_rad_s, sub.E),
    )


def system_for(gaf: GAF, modes, variant: Variant) -> CaseSystem:
    """:func:`case_system` from a structural mode set (``scripts.structure.modal_data.FEModes``)."""
    return case_system(
        gaf, list(modes.mode_id), list(modes.plane), modes.modal_mass, modes.omega_rad_s, variant
    )


def load_case(gaf_path, modes_path, variant_params: dict, linearity_path=None):
    """(CaseSystem, GAF, modes, Variant) of a case from its gaf.h5, modes.h5 and variant.

    ``linearity_path``: the point's linearity.csv, whose GAF change per entry joins the GAF's
    uncertainty (component "linearity", :func:`scripts.aero.linearity.linearity_uncertainty`).
    """
    from scripts.structure.modal_data import FEModes

    gaf = GAF.from_h5(gaf_path)
    if linearity_path is not None:
        import pandas as pd

        from scripts.aero.linearity import linearity_uncertainty

        try:
            table = pd.read_csv(linearity_path)
        except pd.errors.EmptyDataError:  # every entry below the comparison's floor
            table = pd.DataFrame()
        dE = linearity_uncertainty(table, list(gaf.mode_ids))
        gaf.E_uncertainty = {
            **(gaf.E_uncertainty or {}),
            "linearity": np.broadcast_to(dE, gaf.E.shape).copy(),
        }
    modes = FEModes.from_h5(modes_path)
    variant = Variant.from_params(variant_params)
    return system_for(gaf, modes, variant), gaf, modes, variant


def solve_system(sys_: CaseSystem, tol: float = 1e-10) -> list[Pole]:
    """g-method poles of a case system, one per mode in mode order; fails loudly when a root
    does not converge."""
    poles = g_method(sys_.M, sys_.K, sys_.q_dyn_pa, sys_.tabulated, tol=tol, C=sys_.C)
    return in_mode_order(sys_, poles)


def solve_variants(
    sys_: CaseSystem, K: np.ndarray, q_dyn_pa: np.ndarray, tol: float = 1e-10, start=None
):
    """:func:`solve_system` of the case system with other stiffness matrices K (b, n, n) and
    dynamic pressures (b,), its GAF, M and C kept: all b systems in one batched g-method
    (``g_method_many``; a Monte Carlo's samples, ``start`` its nominal poles). A list of b pole
    lists in mode order."""
    many = g_method_many(sys_.M, K, q_dyn_pa, sys_.tabulated, tol=tol, C=sys_.C, start=start)
    return [in_mode_order(sys_, poles) for poles in many]


def in_mode_order(sys_: CaseSystem, poles: list[Pole]) -> list[Pole]:
    # one root per structural mode, in the order of the modes (whatever the frequency order)
    poles = sorted(poles, key=lambda p: p.start_mode)
    bad = [sys_.mode_ids[p.start_mode] for p in poles if not p.converged]
    if bad:
        raise RuntimeError(
            f"g-method did not converge for the roots of modes {bad} (the root left the tabulated "
            f"band 0..{sys_.gaf.omega_rad_s[-1]:.1f} rad/s?); raise gaf.k_max"
        )
    return poles

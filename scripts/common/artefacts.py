"""Data model of the aerodynamic artefacts and their HDF5 layouts (one place for all of them).

| file | dataclass | content |
| --- | --- | --- |
| cfd/<point>/steady.h5 | SteadyCp | steady Cp per panel, convergence history |
| cfd/<point>/mode_<id>/cp.h5 | UnsteadyCp | time, q(t), Cp per panel per step, per-step residual |
| aero/<point>/mode_<id>/forces.h5 | ModalForces | e_n^(m)(t) / q_D for every n (Eq. 10) |
| aero/<point>/gaf.h5 | GAF | E_nm(i omega) on the omega and k grids, quality, uncertainty of E |

The forces are projected from the Cp history with the steady part removed (UnsteadyCp of kind
"dcp"), which the projection's job makes and does not store.

Generalized quantities use modes normalised to unit modal mass (1 kg m^2), shapes in metres per
unit modal coordinate q (dimensionless). Forces are stored per unit dynamic pressure
(e_n / q_D, in m^3) so that they and the GAF do not depend on the density. The uncertainty of
the GAF (``E_uncertainty/<source>``, m^3) bounds |delta E_nm(i omega)| per entry and frequency.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from scripts.common.h5io import read_h5, write_h5


@dataclass
class SteadyCp:
    cp: np.ndarray
    flight: dict
    adapter: tuple[str, str]
    history: dict[str, np.ndarray] = field(default_factory=dict)
    # other per-panel fields of the steady solution (SteadySolution.fields), dimensionless
    fields: dict[str, np.ndarray] = field(default_factory=dict)

    def to_h5(self, path, params: dict) -> None:
        ds = {"cp": (self.cp, "1")}
        for k, v in self.history.items():
            ds[f"history/{k}"] = (v, "1")
        for k, v in self.fields.items():
            ds[f"fields/{k}"] = (v, "1")
        write_h5(
            path,
            ds,
            step="cfd_steady",
            params=params,
            adapter=self.adapter,
            attrs={"flight": self.flight},
        )

    @classmethod
    def from_h5(cls, path) -> SteadyCp:
        d, a = read_h5(path)
        hist = {k.split("/", 1)[1]: v for k, v in d.items() if k.startswith("history/")}
        fields = {k.split("/", 1)[1]: v for k, v in d.items() if k.startswith("fields/")}
        adapter = (a["adapter"], a["adapter_version"])
        return cls(d["cp"], json.loads(a["flight"]), adapter, hist, fields)


@dataclass
class UnsteadyCp:
    """Cp history of one prescribed-motion run (raw, or with the steady part removed)."""

    mode_id: str
    time_s: np.ndarray
    q: np.ndarray
    cp: np.ndarray  # (n_steps, n_panels)
    flight: dict
    adapter: tuple[str, str]
    inner_residual: np.ndarray | None = None
    kind: str = "cp"  # "cp" raw adapter output, "dcp" steady part removed
    # all modes in one run (motion.excitation: simultaneous): mode_id lists the driving modes
    # joined by ",", q is (n_steps, n_inputs) and input m moves on steps [m w, (m + 1) w]
    window_steps: int | None = None
    # a pitch and a yaw mode in one run (motion.excitation: mirror_pairs): mode_id "p,y", q is
    # (n_steps, 2) with equal columns, the responses told apart by the mirror image of the Cp
    mirror_pair: bool = False
    # the CFD's time steps between two stored samples (motion.store_every): time_s is at
    # store_every * dt
    store_every: int = 1

    @property
    def driving_modes(self) -> list[str]:
        return self.mode_id.split(",")

    def to_h5(self, path, params: dict) -> None:
        ds = {
            "time_s": (self.time_s, "s"),
            "q": (self.q, "1 (modal coordinate)"),
            self.kind: (self.cp, "1"),
        }
        if self.inner_residual is not None:
            ds["inner_residual"] = (self.inner_residual, "1")
        step = "cfd_unsteady" if self.kind == "cp" else "project_forces"
        attrs = {"mode_id": self.mode_id, "flight": self.flight, "kind": self.kind}
        if self.window_steps is not None:
            attrs["window_steps"] = int(self.window_steps)
        if self.mirror_pair:
            attrs["mirror_pair"] = True
        if self.store_every != 1:
            attrs["store_every"] = int(self.store_every)
        write_h5(
            path,
            ds,
            step=step,
            params=params,
            adapter=self.adapter,
            compress=True,
            attrs=attrs,
        )

    @classmethod
    def from_h5(cls, path) -> UnsteadyCp:
        d, a = read_h5(path)
        kind = a["kind"]
        return cls(
            a["mode_id"],
            d["time_s"],
            d["q"],
            d[kind],
            json.loads(a["flight"]),
            (a["adapter"], a["adapter_version"]),
            d.get("inner_residual"),
            kind,
            int(a["window_steps"]) if "window_steps" in a else None,
            bool(a.get("mirror_pair", False)),
            int(a.get("store_every", 1)),
        )


@dataclass
class ModalForces:
    """Generalized aerodynamic forces per unit dynamic pressure, e_n^(m)(t) / q_D (Eq. 10)."""

    driving_mode: str
    mode_ids: np.ndarray  # (n,) projection modes
    time_s: np.ndarray
    q: np.ndarray
    force_m3: np.ndarray  # (n_steps, n)
    adapter: tuple[str, str]
    flight: dict
    # all modes in one run: driving_mode lists them joined by ",", q is (n_steps, n_inputs)
    # and input m moves on steps [m w, (m + 1) w] (UnsteadyCp.window_steps)
    window_steps: int | None = None

    @property
    def driving_modes(self) -> list[str]:
        return self.driving_mode.split(",")

    def to_h5(self, path, params: dict) -> None:
        attrs = {"driving_mode": self.driving_mode, "flight": self.flight}
        if self.window_steps is not None:
            attrs["window_steps"] = int(self.window_steps)
        write_h5(
            path,
            {
                "mode_id": (self.mode_ids, "1"),
                "time_s": (self.time_s, "s"),
                "q": (self.q, "1 (modal coordinate)"),
                "force_per_dynamic_pressure": (self.force_m3, "m^3 (e_n / q_D)"),
            },
            step="project_forces",
            params=params,
            adapter=self.adapter,
            attrs=attrs,
        )

    @classmethod
    def from_h5(cls, path) -> ModalForces:
        d, a = read_h5(path)
        return cls(
            a["driving_mode"],
            d["mode_id"],
            d["time_s"],
            d["q"],
            d["force_per_dynamic_pressure"],
            (a["adapter"], a["adapter_version"]),
            json.loads(a["flight"]),
            int(a["window_steps"]) if "window_steps" in a else None,
        )


@dataclass
class GAF:
    """Tabulated GAF matrix E(i omega) (Eq. 12), omega >= 0 on a uniform grid."""

    mode_ids: np.ndarray
    omega_rad_s: np.ndarray
    E: np.ndarray  # (n_omega, n, n) complex, m^3
    reference_length_m: float
    speed_m_s: float
    flight: dict
    adapter: tuple[str, str]
    band_omega_max_rad_s: float
    pulse_floor: np.ndarray | None = None  # (n,) min |Q|/max|Q| over the band per driving mode
    decay: np.ndarray | None = None  # (n,) max |e(t_end)| / max |e| per driving mode
    # measured uncertainty of E: {source: (n_omega, n, n) bound on |delta E_nm(i omega)|, m^3};
    # sources "noise" (pulse floor) and "truncation" (decay) from the identification, and
    # "linearity" (the amplitude check) when the stability stage adds it
    E_uncertainty: dict[str, np.ndarray] | None = None
    # the driving modes of the columns when only some modes were driven (a mesh study's GAF:
    # E is (n_omega, n, n_columns)); None: one column per mode, E square
    driving_mode_ids: np.ndarray | None = None

    @property
    def k(self) -> np.ndarray:
        return self.omega_rad_s * self.reference_length_m / self.speed_m_s

    def to_h5(self, path, params: dict) -> None:
        ds = {
            "mode_id": (self.mode_ids, "1"),
            "omega_rad_s": (self.omega_rad_s, "rad/s"),
            "k": (self.k, "1 (omega L_ref / V)"),
            "E": (self.E, "m^3 (generalized force / (q_D q))"),
        }
        if self.pulse_floor is not None:
            ds["pulse_floor"] = (self.pulse_floor, "1 (min |Q| / max |Q| over the band)")
        if self.decay is not None:
            ds["decay"] = (self.decay, "1 (max |e(t_end)| / max |e|)")
        for source, dE in (self.E_uncertainty or {}).items():
            ds[f"E_uncertainty/{source}"] = (dE, "m^3 (bound on |delta E| per entry, omega)")
        if self.driving_mode_ids is not None:
            ds["driving_mode_id"] = (self.driving_mode_ids, "1 (driving mode of each column of E)")
        write_h5(
            path,
            ds,
            step="identify_gaf",
            params=params,
            adapter=self.adapter,
            attrs={
                "reference_length_m": self.reference_length_m,
                "speed_m_s": self.speed_m_s,
                "band_omega_max_rad_s": self.band_omega_max_rad_s,
                "flight": self.flight,
            },
        )

    @classmethod
    def from_h5(cls, path) -> GAF:
        d, a = read_h5(path)
        return cls(
            d["mode_id"],
            d["omega_rad_s"],
            d["E"],
            float(a["reference_length_m"]),
            float(a["speed_m_s"]),
            json.loads(a["flight"]),
            (a["adapter"], a["adapter_version"]),
            float(a["band_omega_max_rad_s"]),
            d.get("pulse_floor"),
            d.get("decay"),
            {k.split("/", 1)[1]: v for k, v in d.items() if k.startswith("E_uncertainty/")} or None,
            d.get("driving_mode_id"),
        )

    def entry(self, n, m) -> np.ndarray:
        """E_nm(i omega) (n_omega,): the force on mode ``n`` from the motion of mode ``m``."""
        rows = [str(i) for i in self.mode_ids]
        cols = rows if self.driving_mode_ids is None else [str(i) for i in self.driving_mode_ids]
        for mode, ids, what in ((n, rows, "projection"), (m, cols, "driving")):
            if str(mode) not in ids:
                raise KeyError(f"GAF: {mode} is not a {what} mode of this GAF ({ids})")
        return self.E[:, rows.index(str(n)), cols.index(str(m))]

    def uncertainty_subset(self, idx) -> dict[str, np.ndarray] | None:
        """The uncertainty components on the modes ``idx`` (rows and columns)."""
        if not self.E_uncertainty:
            return None
        return {k: v[:, idx][:, :, idx] for k, v in self.E_uncertainty.items()}


@dataclass
class ModesOnSurface:
    mode_ids: np.ndarray
    psi_nodes_m: np.ndarray  # (n, n_nodes, 3)
    psi_centroids_m: np.ndarray  # (n, n_panels, 3)
    # the FE grid points the mapping used and their displacements (None in older files)
    fe_points_m: np.ndarray | None = None  # (n_grid, 3)
    fe_displacement_m: np.ndarray | None = None  # (n, n_grid, 3)
    mapping: str = ""  # how the modes were mapped (scripts/mesh/mode_mapping.py)

    @classmethod
    def from_h5(cls, path) -> ModesOnSurface:
        d, a = read_h5(path)
        params = json.loads(a.get("params_json", "{}") or "{}")
        return cls(
            d["mode_id"],
            d["psi_nodes_m"],
            d["psi_centroids_m"],
            d.get("fe_points_m"),
            d.get("fe_displacement_m"),
            str(params.get("expansion", "")),
        )

    def index(self, mode_id: str) -> int:
        ids = list(self.mode_ids)
        if mode_id not in ids:
            raise ValueError(f"mode id {mode_id!r} is not in modes_on_surface ({ids})")
        return ids.index(mode_id)

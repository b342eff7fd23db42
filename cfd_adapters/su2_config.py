"""SU2 configuration files (``.cfg``) for the steady solve and the dual-time forced-motion run.

The values are those that ran on SU2 8.1 (``su2-reference/steady.cfg`` and ``unsteady.cfg``, the
tests compare key by key): Euler, JST, implicit Euler pseudo-time, dimensional free stream from
pressure and temperature (``FREESTREAM_OPTION= TEMPERATURE_FS``), an absolute residual criterion.
The unsteady run is a 2nd-order dual-time restart from the steady solution (``RESTART_ITER= 2``)
with the wall deformed from Python (``DEFORM_MESH= YES``; no ``SURFACE_MOVEMENT``, no
``MACH_MOTION``: Cp on moving meshes is referenced to ``MACH_MOTION``, default ``MACH_NUMBER``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from cfd_adapters.contract import GAMMA_AIR, R_AIR_J_KGK, FlightCondition

#: history column of each SU2 convergence field the adapter uses
CONV_FIELD_COLUMNS = {
    "RMS_DENSITY": "rms[Rho]",
    "RMS_MOMENTUM-X": "rms[RhoU]",
    "RMS_ENERGY": "rms[RhoE]",
}


@dataclass(frozen=True)
class FreeStream:
    """Free-stream state as SU2 takes it (dimensional, from pressure and temperature)."""

    mach: float
    alpha_deg: float
    pressure_pa: float
    temperature_k: float
    gamma: float = GAMMA_AIR
    gas_constant: float = R_AIR_J_KGK
    sideslip_deg: float = 0.0

    @classmethod
    def from_flight(cls, flight: FlightCondition) -> FreeStream:
        """The free stream of a flight condition (its speed, density and Mach fix p and T)."""
        return cls(flight.mach, flight.alpha_deg, flight.pressure_pa, flight.temperature_k)


@dataclass(frozen=True)
class Numerics:
    """Flow numerics (defaults: the settings that ran in ``su2-reference``).

    ``mglevel`` applies to the steady solve; dual-time inner loops run single grid.
    """

    conv_num_method: str = "JST"
    jst_sensor_coeff: tuple[float, float] = (0.5, 0.02)
    num_method_grad: str = "WEIGHTED_LEAST_SQUARES"
    time_discre: str = "EULER_IMPLICIT"
    cfl: float = 1000.0
    linear_solver: str = "FGMRES"
    linear_solver_prec: str = "ILU"
    linear_solver_error: float = 1e-6
    linear_solver_iter: int = 10
    mglevel: int = 3
    mgcycle: str = "W_CYCLE"


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "YES" if v else "NO"
    if isinstance(v, (tuple, list)):
        return "( " + ", ".join(_fmt(x) for x in v) + " )"
    if isinstance(v, float):
        return repr(v)  # shortest text that reads back as the same double (no rounding)
    return str(v)


def _flow(
    fs: FreeStream,
    wall_marker: str,
    farfield_marker: str,
    reference_length_m: float,
    reference_area_m2: float,
    moment_origin_m: Sequence[float],
) -> dict[str, str]:
    ox, oy, oz = (float(c) for c in moment_origin_m)
    return {
        "SOLVER": "EULER",
        "MATH_PROBLEM": "DIRECT",
        "MACH_NUMBER": _fmt(float(fs.mach)),
        "AOA": _fmt(float(fs.alpha_deg)),
        "SIDESLIP_ANGLE": _fmt(float(fs.sideslip_deg)),
        "FREESTREAM_OPTION": "TEMPERATURE_FS",
        "FREESTREAM_PRESSURE": _fmt(float(fs.pressure_pa)),
        "FREESTREAM_TEMPERATURE": _fmt(float(fs.temperature_k)),
        "GAMMA_VALUE": _fmt(float(fs.gamma)),
        "GAS_CONSTANT": _fmt(float(fs.gas_constant)),
        "REF_DIMENSIONALIZATION": "DIMENSIONAL",
        "REF_ORIGIN_MOMENT_X": _fmt(ox),
        "REF_ORIGIN_MOMENT_Y": _fmt(oy),
        "REF_ORIGIN_MOMENT_Z": _fmt(oz),
        "REF_LENGTH": _fmt(float(reference_length_m)),
        "REF_AREA": _fmt(float(reference_area_m2)),
        "MARKER_EULER": f"( {wall_marker} )",
        "MARKER_FAR": f"( {farfield_marker} )",
        "MARKER_PLOTTING": f"( {wall_marker} )",
        "MARKER_MONITORING": f"( {wall_marker} )",
    }


def _numerics(num: Numerics, mglevel: int) -> dict[str, str]:
    out = {
        "NUM_METHOD_GRAD": num.num_method_grad,
        "CONV_NUM_METHOD_FLOW": num.conv_num_method,
    }
    if num.conv_num_method == "JST":
        out["JST_SENSOR_COEFF"] = _fmt(tuple(float(c) for c in num.jst_sensor_coeff))
    out |= {
        "TIME_DISCRE_FLOW": num.time_discre,
        "CFL_NUMBER": _fmt(num.cfl) if num.cfl != int(num.cfl) else str(int(num.cfl)),
        "CFL_ADAPT": "NO",
        "LINEAR_SOLVER": num.linear_solver,
        "LINEAR_SOLVER_PREC": num.linear_solver_prec,
        "LINEAR_SOLVER_ERROR": _fmt(float(num.linear_solver_error)),
        "LINEAR_SOLVER_ITER": str(int(num.linear_solver_iter)),
        "MGLEVEL": str(int(mglevel)),
    }
    if mglevel > 0:
        out["MGCYCLE"] = num.mgcycle
    return out


def steady_config(
    fs: FreeStream,
    *,
    wall_marker: str,
    farfield_marker: str,
    reference_length_m: float,
    reference_area_m2: float,
    moment_origin_m: Sequence[float] = (0.0, 0.0, 0.0),
    mesh_filename: str = "mesh.su2",
    max_iter: int = 1000,
    residual_minval: float = -10.0,
    conv_field: str = "RMS_DENSITY",
    conv_startiter: int = 10,
    numerics: Numerics | None = None,
    output_files: Sequence[str] = ("RESTART", "SURFACE_CSV"),
    conv_filename: str = "history_steady",
    restart_filename: str = "restart_flow.dat",
    volume_filename: str = "flow_steady",
    surface_filename: str = "surface_steady",
) -> dict[str, str]:
    """Configuration of the steady Euler solve, as an ordered ``KEY -> value text`` mapping.

    Parameters
    ----------
    fs : FreeStream
        Mach, incidence, free-stream pressure and temperature, gas.
    wall_marker, farfield_marker : str
        Marker names of the body (Euler wall) and the far field.
    reference_length_m, reference_area_m2 : float
        Reference length and area of the force coefficients.
    max_iter, residual_minval, conv_field, conv_startiter
        Convergence: stop when ``log10(conv_field) <= residual_minval``, at most ``max_iter``
        iterations.
    numerics : Numerics, optional
        Flow numerics (default :class:`Numerics`).
    output_files, conv_filename, restart_filename, volume_filename, surface_filename
        What SU2 writes, and the file names (SU2 adds ``.csv`` to histories and surfaces).
    """
    num = numerics or Numerics()
    cfg = _flow(
        fs, wall_marker, farfield_marker, reference_length_m, reference_area_m2, moment_origin_m
    )
    cfg = {**dict(list(cfg.items())[:2]), "RESTART_SOL": "NO", **dict(list(cfg.items())[2:])}
    cfg |= _numerics(num, num.mglevel)
    cfg |= {
        "ITER": str(int(max_iter)),
        "CONV_FIELD": conv_field,
        "CONV_RESIDUAL_MINVAL": _fmt_int_if_integral(residual_minval),
        "CONV_STARTITER": str(int(conv_startiter)),
        "SCREEN_OUTPUT": "( INNER_ITER, WALL_TIME, RMS_DENSITY, LIFT, DRAG )",
        "HISTORY_OUTPUT": "( ITER, RMS_RES, AERO_COEFF )",
        "MESH_FILENAME": mesh_filename,
        "MESH_FORMAT": "SU2",
        "TABULAR_FORMAT": "CSV",
        "CONV_FILENAME": conv_filename,
        "RESTART_FILENAME": restart_filename,
        "VOLUME_FILENAME": volume_filename,
        "SURFACE_FILENAME": surface_filename,
        "OUTPUT_FILES": "( " + ", ".join(output_files) + " )",
        "OUTPUT_WRT_FREQ": str(int(max_iter)),
    }
    return cfg


def _fmt_int_if_integral(v: float) -> str:
    return str(int(v)) if float(v) == int(v) else _fmt(float(v))


def unsteady_config(
    fs: FreeStream,
    *,
    wall_marker: str,
    farfield_marker: str,
    reference_length_m: float,
    reference_area_m2: float,
    time_step_s: float,
    n_steps: int,
    moment_origin_m: Sequence[float] = (0.0, 0.0, 0.0),
    mesh_filename: str = "mesh.su2",
    inner_iter: int = 60,
    residual_minval: float = -7.0,
    conv_field: str = "RMS_DENSITY",
    restart_iter: int = 2,
    numerics: Numerics | None = None,
    deform_linear_solver_iter: int = 500,
    deform_linear_solver_error: float = 1e-9,
    output_files: Sequence[str] = ("RESTART",),
    output_wrt_freq: Sequence[int] | None = None,
    conv_filename: str = "history_unst",
    solution_filename: str = "solution_flow.dat",
    restart_filename: str = "restart_unst.dat",
    volume_filename: str = "flow_unst",
    surface_filename: str = "surface_unst",
) -> dict[str, str]:
    """Configuration of the dual-time (2nd order) restart with a Python-deformed wall.

    ``TIME_ITER = restart_iter + n_steps``: the run stops on the iteration count (``MAX_TIME`` is
    set beyond the record so it never stops it). ``RESTART_STEADY_STATE= YES`` declares the two
    restart levels a steady state (no grid-velocity warning). Parameters as in
    :func:`steady_config`, plus the time step and step count, the inner iterations and their
    absolute criterion, and the mesh-deformation linear solver.
    """
    if n_steps < 1:
        raise ValueError(f"unsteady run: n_steps = {n_steps}; give at least one time step")
    if int(restart_iter) < 2:
        raise ValueError(
            f"unsteady run: restart_iter = {restart_iter}; a 2nd-order dual-time restart reads "
            "the time levels RESTART_ITER-2 and RESTART_ITER-1: give at least 2"
        )
    num = numerics or Numerics()
    time_iter = int(restart_iter) + int(n_steps)
    cfg = _flow(
        fs, wall_marker, farfield_marker, reference_length_m, reference_area_m2, moment_origin_m
    )
    cfg |= {
        "TIME_DOMAIN": "YES",
        "TIME_MARCHING": "DUAL_TIME_STEPPING-2ND_ORDER",
        "TIME_STEP": _fmt(float(time_step_s)),
        "MAX_TIME": _fmt(float(max(1.0, 2.0 * time_iter * time_step_s))),
        "TIME_ITER": str(time_iter),
        "INNER_ITER": str(int(inner_iter)),
        "RESTART_SOL": "YES",
        "RESTART_ITER": str(int(restart_iter)),
        "RESTART_STEADY_STATE": "YES",
        "DEFORM_MESH": "YES",
        "MARKER_DEFORM_MESH": f"( {wall_marker} )",
        "DEFORM_STIFFNESS_TYPE": "INVERSE_VOLUME",
        "DEFORM_LINEAR_SOLVER": "CONJUGATE_GRADIENT",
        "DEFORM_LINEAR_SOLVER_PREC": "ILU",
        "DEFORM_LINEAR_SOLVER_ITER": str(int(deform_linear_solver_iter)),
        "DEFORM_LINEAR_SOLVER_ERROR": _fmt(float(deform_linear_solver_error)),
    }
    cfg |= _numerics(num, 0)
    freq = output_wrt_freq or (n_steps, n_steps)
    cfg |= {
        "CONV_FIELD": conv_field,
        "CONV_RESIDUAL_MINVAL": _fmt_int_if_integral(residual_minval),
        "CONV_STARTITER": "0",
        "SCREEN_OUTPUT": "( TIME_ITER, CUR_TIME, INNER_ITER, WALL_TIME, RMS_DENSITY, LIFT, DRAG )",
        "HISTORY_OUTPUT": "( TIME_ITER, CUR_TIME, INNER_ITER, RMS_RES, AERO_COEFF )",
        "MESH_FILENAME": mesh_filename,
        "MESH_FORMAT": "SU2",
        "TABULAR_FORMAT": "CSV",
        "CONV_FILENAME": conv_filename,
        "SOLUTION_FILENAME": solution_filename,
        "RESTART_FILENAME": restart_filename,
        "VOLUME_FILENAME": volume_filename,
        "SURFACE_FILENAME": surface_filename,
        "OUTPUT_FILES": "( " + ", ".join(output_files) + " )",
        "OUTPUT_WRT_FREQ": _fmt(tuple(int(f) for f in freq)),
    }
    return cfg


def cfg_text(cfg: Mapping[str, str], header: str = "") -> str:
    """``KEY= value`` lines, with an optional ``%`` comment header."""
    lines = [f"% {ln}" for ln in header.splitlines()]
    lines += [f"{k}= {v}" for k, v in cfg.items()]
    return "\n".join(lines) + "\n"


def write_cfg(cfg: Mapping[str, str], path: str | Path, header: str = "") -> None:
    """Write a configuration atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}")
    try:
        tmp.write_text(cfg_text(cfg, header))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def read_cfg(path: str | Path) -> dict[str, str]:
    """Parse an SU2 ``.cfg`` (``%`` comments, ``KEY= value``) into ``KEY -> value text``."""
    out: dict[str, str] = {}
    for ln in Path(path).read_text().splitlines():
        ln = ln.split("%", 1)[0].strip()
        if not ln:
            continue
        key, sep, val = ln.partition("=")
        if not sep:
            raise ValueError(f"{path}: line {ln!r} is not KEY= value")
        out[key.strip().upper()] = val.strip()
    return out


def parse_value(text: str):
    """A configuration value as Python: float, tuple (for ``( a, b )``) or the text itself."""
    t = text.strip()
    if t.startswith("(") and t.endswith(")"):
        return tuple(parse_value(x) for x in t[1:-1].split(",") if x.strip())
    try:
        return float(t)
    except ValueError:
        return t

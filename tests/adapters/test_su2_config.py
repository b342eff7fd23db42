"""The configuration writer, key by key against the configurations that ran on SU2 8.1."""

from pathlib import Path

import pytest

from cfd_adapters.contract import R_AIR_J_KGK, FlightCondition
from cfd_adapters.su2_config import (
    FreeStream,
    cfg_text,
    parse_value,
    read_cfg,
    steady_config,
    unsteady_config,
    write_cfg,
)

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "tests" / "data" / "su2-reference"  # real SU2 8.1 files (README there)

# the inputs of the reference runs (NACA0012, M 0.5, alpha 1 deg, sea-level free stream)
FS = FreeStream(
    mach=0.5,
    alpha_deg=1.0,
    pressure_pa=101325.0,
    temperature_k=288.15,
    gamma=1.4,
    gas_constant=287.058,
)
COMMON = dict(
    wall_marker="airfoil",
    farfield_marker="farfield",
    reference_length_m=1.0,
    reference_area_m2=1.0,
    moment_origin_m=(0.25, 0.0, 0.0),
)


def _compare(ours: dict, ref: dict, extra: set[str]):
    assert set(ref) - set(ours) == set(), "keys the writer misses"
    assert set(ours) - set(ref) == extra
    for key, val in ref.items():
        assert parse_value(ours[key]) == parse_value(val), key


def test_steady_config_matches_reference():
    ours = steady_config(FS, **COMMON, output_files=("RESTART", "SURFACE_CSV", "SURFACE_PARAVIEW"))
    _compare(ours, read_cfg(REF / "steady.cfg"), set())


def test_unsteady_config_matches_reference():
    ours = unsteady_config(
        FS,
        **COMMON,
        time_step_s=2.94e-4,
        n_steps=10,
        output_files=("RESTART", "SURFACE_CSV"),
        output_wrt_freq=(1, 1),
    )
    # documented addition (su2-reference README): no grid-velocity warning on the restart
    _compare(ours, read_cfg(REF / "unsteady.cfg"), {"RESTART_STEADY_STATE"})
    assert ours["TIME_ITER"] == "12" and ours["RESTART_ITER"] == "2"
    assert "MACH_MOTION" not in ours and "SURFACE_MOVEMENT" not in ours


def test_write_read_round_trip(tmp_path):
    cfg = steady_config(FS, **COMMON)
    write_cfg(cfg, tmp_path / "a.cfg", "header line")
    assert read_cfg(tmp_path / "a.cfg") == cfg
    assert cfg_text(cfg, "h").startswith("% h\nSOLVER= EULER\n")


def test_freestream_from_flight_is_consistent():
    """SU2 derives density and speed from p, T, M and its gas constant: they must return the
    flight's own density and speed."""
    f = FlightCondition(mach=0.855, alpha_deg=1.0, speed_m_s=287.03, density_kg_m3=0.842)
    fs = FreeStream.from_flight(f)
    assert fs.gas_constant == R_AIR_J_KGK
    rho = fs.pressure_pa / (fs.gas_constant * fs.temperature_k)
    v = fs.mach * (fs.gamma * fs.gas_constant * fs.temperature_k) ** 0.5
    assert rho == pytest.approx(f.density_kg_m3, rel=1e-12)
    assert v == pytest.approx(f.speed_m_s, rel=1e-12)
    cfg = steady_config(
        fs,
        wall_marker="wall",
        farfield_marker="farfield",
        reference_length_m=2.526,
        reference_area_m2=7.07,
    )
    assert float(cfg["FREESTREAM_PRESSURE"]) == pytest.approx(f.pressure_pa, rel=1e-12)


def test_unsteady_needs_a_step():
    with pytest.raises(ValueError, match="at least one time step"):
        unsteady_config(FS, **COMMON, time_step_s=1e-3, n_steps=0)


def test_unsteady_needs_two_restart_levels():
    """2nd-order dual time reads the levels RESTART_ITER-2 and RESTART_ITER-1."""
    with pytest.raises(ValueError, match="at least 2"):
        unsteady_config(FS, **COMMON, time_step_s=1e-3, n_steps=4, restart_iter=1)


def test_values_are_written_without_rounding():
    """SU2 moves the mesh with the .cfg's TIME_STEP, the motion uses its own dt: they must agree
    to the last bit (and so must the free stream the Python Cp is referenced to)."""
    dt = 1.2345678912345e-5
    fs = FreeStream(
        mach=0.855, alpha_deg=1.0, pressure_pa=70123.456789012345, temperature_k=281.23456789012345
    )
    cfg = unsteady_config(fs, **COMMON, time_step_s=dt, n_steps=4)
    assert float(cfg["TIME_STEP"]) == dt
    assert float(cfg["FREESTREAM_PRESSURE"]) == fs.pressure_pa
    assert float(cfg["FREESTREAM_TEMPERATURE"]) == fs.temperature_k
    assert float(cfg["MAX_TIME"]) > (2 + 4) * dt  # TIME_ITER, not MAX_TIME, ends the run

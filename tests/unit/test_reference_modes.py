"""The reference modes of benchmarks/surrogate_vs_euler.py (the ones the 3-D Euler runs of
../shared/euler-reference used): free-free uniform-beam bending modes on rigid or sheared
sections."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_PATH = Path(__file__).resolve().parents[2] / "benchmarks" / "surrogate_vs_euler.py"
_spec = importlib.util.spec_from_file_location("surrogate_vs_euler", _PATH)
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


def test_beam_modes_are_free_free_and_normalised():
    """w'' and w''' vanish at both free ends (finite differences of beam_mode's w'), max |w| = 1
    with w(0) = +1, and beam_mode's w' is the derivative of its w."""
    length = bench.BEAM_LENGTH_M
    h = 1e-4
    for bl in bench.BETA_L:
        x = np.linspace(0.0, length, 3001)
        w, dw = bench.beam_mode(bl, x)
        assert w[0] == pytest.approx(1.0, abs=1e-12)
        assert np.abs(w).max() == pytest.approx(1.0, abs=1e-9)
        np.testing.assert_allclose(np.gradient(w, x)[1:-1], dw[1:-1], atol=2e-4)
        b = bl / length
        for end in (0.0, length):
            xs = end + h * np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
            d1 = bench.beam_mode(bl, xs)[1]
            d2 = (d1[3] - d1[1]) / (2 * h)  # w''
            d3 = (d1[3] - 2 * d1[2] + d1[1]) / h**2  # w'''
            # beta L is given to 6 digits (the README's); at x = L the hyperbolic terms (cosh
            # beta L ~ 1.3e3) amplify that rounding: 1e-3 of the scale b^k is what it allows
            assert abs(d2) < 1e-3 * b**2
            assert abs(d3) < 1e-3 * b**3


def test_rigid_and_sheared_sections():
    """Rigid sections turn with the axis slope (axial displacement -w' z); sheared sections have
    the same lateral field and no axial displacement; tilt and slide split the axial part at the
    base plane, their axial parts adding up to rigid's; a bad value is refused by name."""
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(0, 30, 50), rng.uniform(-1.5, 1.5, (50, 2))])
    rigid = bench.reference_fields(pts)
    sheared = bench.reference_fields(pts, "sheared")
    for i, bl in enumerate(bench.BETA_L):
        w, dw = bench.beam_mode(bl, pts[:, 0])
        np.testing.assert_array_equal(rigid[i, :, 2], w)
        np.testing.assert_array_equal(sheared[i, :, 2], w)
        np.testing.assert_array_equal(rigid[i, :, 0], -dw * pts[:, 2])
    assert not sheared[:, :, 0].any() and not sheared[:, :, 1].any() and not rigid[:, :, 1].any()
    # the axial part split at the base plane: the base turns (tilt) or everything else (slide)
    pts[:5, 0] = bench.BEAM_LENGTH_M
    rigid = bench.reference_fields(pts)
    tilt = bench.reference_fields(pts, "tilt")
    slide = bench.reference_fields(pts, "slide")
    np.testing.assert_array_equal(tilt[:, :, 0] + slide[:, :, 0], rigid[:, :, 0])
    np.testing.assert_array_equal(tilt[:, :, 2], rigid[:, :, 2])
    np.testing.assert_array_equal(slide[:, :, 2], rigid[:, :, 2])
    assert not tilt[:, 5:, 0].any() and tilt[:, :5, 0].all()
    np.testing.assert_array_equal(slide[:, :5, 0], 0.0)
    with pytest.raises(ValueError, match="sections: 'twisted'"):
        bench.reference_fields(pts, "twisted")


def test_the_rounded_base_edge_is_a_quarter_circle_ending_at_the_base_plane():
    import yaml

    from scripts.mesh.surface_mesh import body_radius, parse_geometry

    root = Path(__file__).resolve().parents[2]
    geometry = yaml.safe_load((root / "config/vehicles/vega_like.yaml").read_text())["geometry"]
    rounded = bench.rounded_base_edge(geometry, 0.3)
    segs = parse_geometry(rounded)
    assert segs[-1].x1 == 30.0 and segs[-1].r1 == pytest.approx(1.2, abs=1e-12)
    # the cones' ends on the circle of radius 0.3 about (29.7, 1.2); the cylinder up to 29.7
    ends = np.array([[s.x1, s.r1] for s in segs if s.x0 >= 29.7 - 1e-12])
    np.testing.assert_allclose(np.hypot(ends[:, 0] - 29.7, ends[:, 1] - 1.2), 0.3, atol=1e-12)
    assert body_radius(segs, np.array([29.0, 29.7]))[0] == 1.5
    with pytest.raises(ValueError, match="must end in a cylinder"):
        bench.rounded_base_edge({"segments": [{"kind": "ogive", "x_end_m": 6.0}]}, 0.3)


def test_merge_rows_replaces_the_same_run_only(tmp_path):
    import pandas as pd

    path = tmp_path / "regions.csv"
    keys = ["su2_setting", "sections"]
    old = pd.DataFrame(
        {"su2_setting": ["a", "a", "b"], "sections": ["rigid", "sheared", "rigid"], "re": [1, 2, 3]}
    )
    assert bench.merge_rows(old, path, keys) is old  # no file yet
    old.to_csv(path, index=False)
    new = pd.DataFrame({"su2_setting": ["a"], "sections": ["rigid"], "re": [9]})
    got = bench.merge_rows(new, path, keys)
    assert sorted(zip(got.su2_setting, got.sections, got.re, strict=True)) == [
        ("a", "rigid", 9),
        ("a", "sheared", 2),
        ("b", "rigid", 3),
    ]
    pd.DataFrame({"re": [1]}).to_csv(path, index=False)
    with pytest.raises(SystemExit, match="no columns"):
        bench.merge_rows(new, path, keys)

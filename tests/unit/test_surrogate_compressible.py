"""The surrogate's compressible_potential theory (cfd_adapters/surrogate_compressible.py): its
kernel against the convected wave equation, the infinite cylinder in closed form, the limit
M -> 0, s -> 0 of slender-body theory, the time route against the frequency route, and the
theory option."""

import numpy as np
import pytest
from scipy.special import kv

from cfd_adapters import surrogate_compressible as C
from cfd_adapters.contract import FlightCondition, PrescribedMotion, SurfaceMesh
from cfd_adapters.surrogate import SurrogateAdapter
from scripts.aero.project_forces import project_pressure_on_modes
from scripts.mesh.surface_mesh import build_surface_mesh

THEORY = "compressible_potential"


def _green(x, y, z, s, c, mach):
    b2 = 1 - mach**2
    r1 = np.sqrt(x**2 + b2 * (y**2 + z**2))
    return -np.exp(-s * (r1 - mach * x) / (c * b2)) / (4 * np.pi * r1)


def test_kernel_solves_the_convected_wave_equation():
    """G satisfies lap G - (s + V d/dx)^2 G / c^2 = 0 off the source (finite differences), and
    the doublet kernels are -dG/drho and its r and x derivatives."""
    c, mach, s = 1.3, 0.6, 2.1 + 0.5j
    v = mach * c
    p, h = np.array([0.7, 0.3, -0.4]), 1e-3
    e = np.eye(3) * h

    def f(q):
        return _green(*q, s, c, mach)

    d1 = [(f(p + e[i]) - f(p - e[i])) / (2 * h) for i in range(3)]
    d2 = [(f(p + e[i]) - 2 * f(p) + f(p - e[i])) / h**2 for i in range(3)]
    residual = sum(d2) - (s**2 * f(p) + 2 * s * v * d1[0] + v**2 * d2[0]) / c**2
    assert abs(residual) < 1e-5 * abs(f(p))
    x, rho = 0.7, 0.5
    kappa = s / (c * (1 - mach**2))

    def g_of(x, rho):
        return C.doublet_kernels(np.array(x), np.array(rho), kappa, mach)

    def green_rho(x, rho):
        return _green(x, 0.0, rho, s, c, mach)

    g, g_r, g_x = g_of(x, rho)
    assert g == pytest.approx(-(green_rho(x, rho + h) - green_rho(x, rho - h)) / (2 * h), rel=1e-4)
    assert g_r == pytest.approx((g_of(x, rho + h)[0] - g_of(x, rho - h)[0]) / (2 * h), rel=1e-4)
    assert g_x == pytest.approx((g_of(x + h, rho)[0] - g_of(x - h, rho)[0]) / (2 * h), rel=1e-4)


@pytest.mark.parametrize(
    "omega, k",
    [(0.0, 0.3), (50.0, 0.3), (125.0, -0.628), (125.0, 0.628), (300.0, 0.2)],
)
def test_long_cylinder_against_the_infinite_cylinder(omega, k):
    """A travelling wash D a = exp(i k x) on a 300 m cylinder of R = 1.5 m at M 0.855: midway the
    pressure is the infinite cylinder's, Phi(R) = K1(g R) / (g K1'(g R)) D a with
    g^2 = k^2 + (s + i V k)^2 / c^2 (Re g > 0 as s -> i omega from the right: evanescent and
    radiating waves alike), P = -(2 / V^2) (s + i V k) Phi."""
    r, length, mach, v = 1.5, 300.0, 0.855, 287.03
    c = v / mach
    xr = np.linspace(0.0, length, 3001)
    rr = np.full_like(xr, r)
    rr[:20] = r * np.sqrt(np.linspace(0.0, 1.0, 20))  # a blunt nose
    line = C.DoubletLine(xr, rr, mach, v)
    s = 1j * omega
    xe = np.array([140.0, 150.0, 160.0])
    p = line.pressure(s, np.exp(1j * k * line.x_coll), line.evaluator(xe, np.full(3, r)))
    g = np.sqrt(k**2 + (1e-9 + s + 1j * v * k) ** 2 / c**2)
    z = g * r
    phi = kv(1, z) / (g * (-kv(0, z) - kv(1, z) / z))
    exact = -(2 / v**2) * (s + 1j * v * k) * phi * np.exp(1j * k * xe)
    assert np.abs(p / exact - 1).max() < 1e-2


def _slender_geometry(scale):
    return {
        "segments": [
            {"kind": "ogive", "x_end_m": 6.0, "radius_end_m": 1.3 * scale},
            {"kind": "cone", "x_end_m": 7.0, "radius_end_m": 1.5 * scale},
            {"kind": "cylinder", "x_end_m": 30.0},
        ],
        "base": "flat",
    }


def _lateral_fields(mesh, x0=12.0):
    x = mesh.nodes_m[:, 0]
    f = np.zeros((3, mesh.n_nodes, 3))
    f[0, :, 2] = 1.0  # translation
    f[1, :, 2] = x - x0  # linear field (sections translate only)
    f[2, :, 2] = np.cos(2 * np.pi * x / 30.0)  # a bending-like field
    return f


def test_incompressible_low_frequency_slender_limit_is_slender_body_theory():
    """M -> 0, s -> 0 on a slender body (the default shape at a tenth of its radius): E(s) of a
    linear and a bending-like field within 3 % of the slender-body A0 + A1 s + A2 s^2, entry by
    entry on the natural scale sqrt(|E_nn| |E_mm|); at the default thickness the 3-D induction the
    new theory keeps moves E by several times more (so the check can fail)."""
    flight = FlightCondition(0.01, 0.0, 3.4, 1.2, 2.526)  # c = 340 m/s, V L / c << 1
    w = np.array([0.0, 0.02, 0.05]) * flight.speed_m_s / 30.0  # omega L / V <= 0.05
    errs = {}
    for scale in (0.1, 1.0):
        mesh = build_surface_mesh(_slender_geometry(scale), 0.15, 16, 12)
        f = _lateral_fields(mesh)[1:]
        sb = SurrogateAdapter(crossflow_cdc=0.0)
        new = SurrogateAdapter(crossflow_cdc=0.0, theory=THEORY)
        e_sb = sb.frequency_response(mesh, flight, f, 1j * w)
        e_new = new.frequency_response(mesh, flight, f, 1j * w)
        d = np.sqrt(np.abs(np.diagonal(e_sb, axis1=1, axis2=2)).max(axis=0))
        errs[scale] = (np.abs(e_new - e_sb).max(axis=0) / np.outer(d, d)).max()
    assert errs[0.1] < 0.03, errs
    assert errs[1.0] > 4 * errs[0.1], errs


def test_compressibility_moves_e_with_mach_at_fixed_reduced_frequency():
    """Slender-body E depends on M only through nothing at fixed V; the new theory's does."""
    mesh = build_surface_mesh(_slender_geometry(1.0), 0.3, 16, 8)
    f = _lateral_fields(mesh)[2:]
    out = {}
    for mach in (0.3, 0.8, 0.9):
        fl = FlightCondition(mach, 0.0, 287.03, 0.842, 2.526)
        out[mach] = SurrogateAdapter(theory=THEORY).frequency_response(mesh, fl, f, [100j])[0, 0, 0]
    assert abs(out[0.9] - out[0.8]) > 0.02 * abs(out[0.8])
    assert abs(out[0.8] - out[0.3]) > abs(out[0.9] - out[0.8])


def _beam_fields(points, beta_l=7.85320, length=30.0):
    b = beta_l / length
    x = points[:, 0]
    sg = (np.cosh(beta_l) - np.cos(beta_l)) / (np.sinh(beta_l) - np.sin(beta_l))
    w = np.cosh(b * x) + np.cos(b * x) - sg * (np.sinh(b * x) + np.sin(b * x))
    dw = b * (np.sinh(b * x) - np.sin(b * x) - sg * (np.cosh(b * x) + np.cos(b * x)))
    f = np.zeros((1, points.shape[0], 3))
    f[0, :, 0] = -dw * points[:, 2] / 2
    f[0, :, 2] = w / 2
    return f


@pytest.fixture(scope="module")
def coarse():
    geometry = _slender_geometry(1.0)
    return build_surface_mesh(geometry, 0.3, 16, 8)


def test_time_route_matches_frequency_response(coarse, flight):
    """The time-stepped run (band means of the moving panels, FFT convolution) projected with
    the workflow's Eq. 10 and identified by the FFT ratio equals frequency_response (ring
    spline, Gauss quadrature) within 1 % of |E| over the band; the run starts from rest and is
    linear."""
    mesh: SurfaceMesh = coarse
    f = _beam_fields(mesh.nodes_m)
    fc = _beam_fields(mesh.panel_geometry().centroid_m)
    ad = SurrogateAdapter(theory=THEORY)
    steady = ad.steady(mesh, flight)
    dt = 2.5e-4
    t = dt * np.arange(800)
    q = 0.01 * np.exp(-(((t - 0.025) / 0.005) ** 2))
    one = ad.unsteady(mesh, flight, PrescribedMotion(f[0], t, q), steady)
    two = ad.unsteady(mesh, flight, PrescribedMotion(f[0], t, 2 * q), steady)
    d1, d2 = one.cp - steady.cp, two.cp - steady.cp
    scale = np.abs(d1).max()
    assert np.abs(d2 - 2 * d1).max() < 1e-8 * scale
    assert np.abs(d1[0]).max() < 5e-3 * scale  # the discretised theory is causal to this
    e = project_pressure_on_modes(mesh, d1, q, f[0], fc)[:, 0]
    n_pad = 1 << 15
    w = 2 * np.pi * np.fft.rfftfreq(n_pad, dt)
    band = (w > 0) & (w <= 126.0)
    e_id = np.fft.rfft(e, n_pad)[band] / np.fft.rfft(q, n_pad)[band]
    sel = np.arange(band.sum())[:: max(1, band.sum() // 12)]
    exact = ad.frequency_response(mesh, flight, f, 1j * w[band][sel])[:, 0, 0]
    rel = np.abs(e_id[sel] - exact) / np.abs(exact)
    assert rel.max() < 0.01, rel
    # and it is a different theory from the slender body's (the check can tell them apart)
    sb = SurrogateAdapter().frequency_response(mesh, flight, f, 1j * w[band][sel])[:, 0, 0]
    assert (np.abs(e_id[sel] - sb) / np.abs(sb)).max() > 0.1


def test_theory_option_is_validated_and_slender_body_stays_the_default(surface, flight, psi):
    with pytest.raises(ValueError) as err:
        SurrogateAdapter(theory="euler")
    msg = str(err.value)
    assert "cfd.options.surrogate.theory = 'euler'" in msg
    assert "slender_body" in msg and THEORY in msg and "\n" not in msg
    a = SurrogateAdapter().frequency_response(surface, flight, psi[0][:2], [0.0, 50j])
    b = SurrogateAdapter(theory="slender_body").frequency_response(
        surface, flight, psi[0][:2], [0.0, 50j]
    )
    assert np.array_equal(a, b)
    assert SurrogateAdapter().version == "1.2"
    assert SurrogateAdapter(theory=THEORY).version != "1.2"  # artefacts tell them apart

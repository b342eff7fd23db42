"""The surrogate against the closed form of slender-body theory, and the identified GAF
against the surrogate's exact frequency response."""

import numpy as np
import pytest

from cfd_adapters.contract import FlightCondition, PrescribedMotion, SteadySolution
from cfd_adapters.surrogate import SurrogateAdapter
from scripts.mesh.surface_mesh import body_radius, build_surface_mesh, parse_geometry


def _analytic_body(vehicle, n=400001):
    segs = parse_geometry(vehicle["geometry"])
    x = np.linspace(0.0, segs[-1].x1, n)
    r = body_radius(segs, x)
    return x, np.pi * r**2, r


def test_exact_response_matches_closed_form(vehicle, flight):
    """Lateral fields (no axial part): E = A0 + A1 s + A2 s^2 of METHOD.md, integrated here
    on the analytic geometry, independently of the mesh-based quadrature."""
    mesh = build_surface_mesh(vehicle["geometry"], 0.1, 16, 20)
    x_n = mesh.nodes_m[:, 0]
    x0 = 12.0
    f = np.zeros((2, mesh.n_nodes, 3))
    f[0, :, 2] = 1.0  # translation in z
    f[1, :, 2] = x_n - x0  # linear lateral field psi = x - x0 (sections translate only)
    adapter = SurrogateAdapter(crossflow_cdc=0.0)
    A0, A1, A2 = adapter.frequency_response_coefficients(mesh, flight, f)
    x, S, _ = _analytic_body(vehicle)
    V = flight.speed_m_s
    vol = np.trapezoid(S, x)
    psi = [np.ones_like(x), x - x0]
    dpsi = [np.zeros_like(x), np.ones_like(x)]
    S1 = np.gradient(S, x)
    for n in range(2):
        for m in range(2):
            a2 = -(2 / V**2) * np.trapezoid(S * psi[n] * psi[m], x)
            a1 = -(2 / V) * np.trapezoid(psi[n] * (2 * S * dpsi[m] + S1 * psi[m]), x)
            # A0 = -2 int psi_n (S psi_m')' = -2 [psi_n S psi_m']_0^L + 2 int S psi_n' psi_m'
            a0 = -2 * psi[n][-1] * S[-1] * dpsi[m][-1] + 2 * np.trapezoid(S * dpsi[n] * dpsi[m], x)
            assert A2[n, m] == pytest.approx(a2, rel=2e-4)
            assert A1[n, m] == pytest.approx(a1, rel=2e-4)
            assert A0[n, m] == pytest.approx(a0, rel=2e-4, abs=1e-12)
    # the open base: A1 of a translation is -(2/V) S_base, A2 is -2 volume / V^2
    assert A1[0, 0] == pytest.approx(-2 * S[-1] / V, rel=2e-4)
    assert A2[0, 0] == pytest.approx(-2 * vol / V**2, rel=2e-4)


def test_crossflow_splits_planes_and_vanishes_at_zero_incidence(vehicle, flight):
    mesh = build_surface_mesh(vehicle["geometry"], 0.2, 16, 10)
    f = np.zeros((2, mesh.n_nodes, 3))
    f[0, :, 2] = 1.0
    f[1, :, 1] = 1.0
    adapter = SurrogateAdapter()
    _, A1, _ = adapter.frequency_response_coefficients(mesh, flight, f)
    _, b1, _ = adapter.frequency_response_coefficients(
        mesh, FlightCondition(**{**flight.as_dict(), "alpha_deg": 0.0}), f
    )
    x, _, r = _analytic_body(vehicle)
    c = 4 * 0.65 * 0.35 * np.radians(1.0) / flight.speed_m_s * np.trapezoid(r, x)
    assert A1[0, 0] - b1[0, 0] == pytest.approx(-c, rel=1e-3)  # pitch: full term
    assert A1[1, 1] - b1[1, 1] == pytest.approx(-c / 2, rel=1e-3)  # yaw: half
    assert b1[0, 0] == pytest.approx(b1[1, 1], rel=1e-12)  # planes equal at alpha = 0
    assert abs(A1[0, 1]) < 1e-12 * abs(A1[0, 0])


def test_surrogate_is_linear_and_starts_from_steady(surface, flight, psi):
    adapter = SurrogateAdapter()
    steady = adapter.steady(surface, flight)
    t = 2.5e-4 * np.arange(200)
    q = np.exp(-(((t - 0.025) / 0.005) ** 2))
    one = adapter.unsteady(surface, flight, PrescribedMotion(psi[0][0], t, q), steady)
    two = adapter.unsteady(surface, flight, PrescribedMotion(psi[0][0], t, 2 * q), steady)
    d1, d2 = one.cp - steady.cp, two.cp - steady.cp
    scale = np.abs(d1).max()
    assert scale > 0
    assert np.abs(d2 - 2 * d1).max() < 1e-8 * scale  # roundoff of Cp ~ 1 against dCp
    assert np.abs(d1[0]).max() < 1e-6 * scale


def test_steady_incidence_loads_windward_side(surface, flight):
    adapter = SurrogateAdapter()
    cp1 = adapter.steady(surface, flight).cp
    cp0 = adapter.steady(surface, FlightCondition(**{**flight.as_dict(), "alpha_deg": 0.0})).cp
    c = surface.panel_geometry().centroid_m
    nose = (c[:, 0] > 1.0) & (c[:, 0] < 5.0)
    # the flow comes from -z at positive alpha: pressure rises on the -z side of the nose
    assert (cp1 - cp0)[nose & (c[:, 2] < -0.5)].min() > 0
    assert (cp1 - cp0)[nose & (c[:, 2] > 0.5)].max() < 0


def test_identified_gaf_matches_exact_response(identified, psi, surface, flight):
    """Issue 2: max relative error < 1 % over 0 < k < 1.1 for every entry above the floor
    (1e-6 of the largest entry; the cross-plane entries are zero in this theory)."""
    gaf, adapter = identified
    band = (gaf.k > 0) & (gaf.k <= 1.1)
    E_id = gaf.E[band]
    E_ex = adapter.frequency_response(surface, flight, psi[0], 1j * gaf.omega_rad_s[band])
    size = np.abs(E_ex).max(axis=0)
    floor = 1e-6 * size.max()
    above = size > floor
    assert above.sum() >= 32  # the two 4x4 plane blocks
    rel = np.abs(E_id - E_ex).max(axis=0) / size
    assert rel[above].max() < 0.01, rel
    # below the floor the identified entries are as small as the exact ones
    assert np.abs(E_id).max(axis=0)[~above].max() < 1e-6 * size.max()
    assert gaf.pulse_floor.min() > 0.9 and gaf.decay.max() < 1e-8


def _discrete_coefficients(adapter, surface, flight, fields, fields_at_centroids):
    """A0, A1, A2 of the time route: its per-panel pressure operators projected with Eq. 10."""
    from scripts.aero.project_forces import area_vector_polynomial

    out = np.zeros((3, len(fields), len(fields)))
    for m, field in enumerate(fields):
        ops = adapter.pressure_operators(surface, flight, field)
        a0 = area_vector_polynomial(surface, field)[0]
        g = np.einsum("pk,npk->pn", a0, fields_at_centroids)
        for k in range(3):
            out[k][:, m] = -ops[k] @ g
    return out


def test_time_route_keeps_the_open_base_damping_exactly(vehicle, flight):
    """The time route is in flux form: for a translation its damping term is the open base's
    -(2/V) S_base to round-off (a sum of interior terms would leave an O(h^2) remainder of the
    ogive and cone, and the flat panels would lose (pi/n)^2 / 6 of the load), and its
    apparent mass -2 volume / V^2 of the body with R linear between rings."""
    mesh = build_surface_mesh(vehicle["geometry"], 0.3, 16, 6)
    f = np.zeros((1, mesh.n_nodes, 3))
    f[0, :, 2] = 1.0
    fc = np.zeros((1, mesh.n_panels, 3))
    fc[0, :, 2] = 1.0
    adapter = SurrogateAdapter(crossflow_cdc=0.0)
    D0, D1, D2 = _discrete_coefficients(adapter, mesh, flight, f, fc)
    A0, A1, A2 = adapter.frequency_response_coefficients(mesh, flight, f)
    base = mesh.nodes_m[:, 0] == mesh.nodes_m[:, 0].max()
    r_base = np.hypot(mesh.nodes_m[base, 1], mesh.nodes_m[base, 2]).max()
    V = flight.speed_m_s
    assert D1[0, 0] == pytest.approx(-2 * np.pi * r_base**2 / V, rel=1e-12)
    assert D1[0, 0] == pytest.approx(A1[0, 0], rel=1e-12)
    assert D2[0, 0] == pytest.approx(A2[0, 0], rel=1e-12)
    assert abs(D0[0, 0]) < 1e-12 * abs(D1[0, 0]) * V


def test_time_route_damping_terms_on_the_default_mesh(surface, flight, psi):
    """The damping term A1_nn of every default mode (the small part of a pole's shift: pair 2
    moves the base little) from the time route's operators within 1e-3 of the exact one on the
    default mesh (measured 3.6e-4, pair 2; adapter version 1.1, each interval's panels carrying
    its load, 8.8e-3, pair 2; before the flux form 2.2e-2), A0_nn and A2_nn within 1e-4 (1.4e-5
    and 1.2e-5; version 1.1: 5.6e-4 and 4.5e-4). What remains is O(h^2) axially, not the
    rings' faceting (the same with 64 panels around)."""
    adapter = SurrogateAdapter()
    D = _discrete_coefficients(adapter, surface, flight, psi[0], psi[1])
    A = adapter.frequency_response_coefficients(surface, flight, psi[0])
    rel = np.abs(np.diag(D[1]) - np.diag(A[1])) / np.abs(np.diag(A[1]))
    assert rel.max() < 1e-3, rel
    for k in (0, 2):
        rel = np.abs(np.diag(D[k]) - np.diag(A[k])) / np.abs(np.diag(A[k]))
        assert rel.max() < 1e-4, (k, rel)


def _quadratic_section_field(points, coef):
    """Rigid sections carried by the axis a(x) = c0 + c1 x + c2 x^2 (coef (3, 2): y and z):
    Psi = (-a'(x) . (y, z), a(x)), the sections turning with the axis slope."""
    x = points[:, 0]
    a = coef[0] + coef[1] * x[:, None] + coef[2] * x[:, None] ** 2
    a1 = coef[1] + 2.0 * coef[2] * x[:, None]
    return np.column_stack([-(a1 * points[:, 1:]).sum(axis=1), a])


def _continuous_coefficients(vehicle, dx, nose_cells, flight, coefs, eta=0.65, cdc=0.35):
    """A0, A1, A2 of slender-body theory in closed form for the axes a_m(x) (coefs (n, 3, 2)),
    on the body of revolution through the mesh's rings (R linear between the stations):
    E_nm = -int l_m . (a_n + R R' a_n') dx, l = (2 / V^2) D (S D a) + pi R W D a (METHOD.md),
    Gauss-Legendre on every interval (exact for these polynomials)."""
    from scripts.mesh.surface_mesh import axial_stations

    segs = parse_geometry(vehicle["geometry"])
    xs = axial_stations(segs, dx, nose_cells)
    rs = body_radius(segs, xs)
    g, gw = np.polynomial.legendre.leggauss(8)
    h = np.diff(xs)
    x = (xs[:-1, None] + 0.5 * h[:, None] * (g + 1)).ravel()
    wq = (0.5 * h[:, None] * gw).ravel()
    slope = np.repeat(np.diff(rs) / h, g.size)
    r = np.repeat(rs[:-1], g.size) + slope * (x - np.repeat(xs[:-1], g.size))
    s, s1 = np.pi * r**2, 2 * np.pi * r * slope
    a = (
        coefs[:, None, 0]
        + coefs[:, None, 1] * x[None, :, None]
        + coefs[:, None, 2] * x[None, :, None] ** 2
    )
    a1 = coefs[:, None, 1] + 2 * coefs[:, None, 2] * x[None, :, None]
    a2 = 2 * coefs[:, None, 2] + 0 * x[None, :, None]
    c = a + (r * slope)[None, :, None] * a1
    v = flight.speed_m_s
    w = 4 * eta * cdc * abs(np.radians(flight.alpha_deg)) / (np.pi * v) * np.array([0.5, 1.0])
    loads = (
        2 * (s[:, None] * a2 + s1[:, None] * a1) + np.pi * r[:, None] * v * w * a1,
        (2 / v) * (2 * s[:, None] * a1 + s1[:, None] * a) + np.pi * r[:, None] * w * a,
        (2 / v**2) * s[:, None] * a,
    )
    return [-np.einsum("nqk,mqk,q->nm", c, load, wq) for load in loads]


@pytest.mark.parametrize("dx, nc", [(0.3, 16), (0.5, 8)])
def test_time_route_projects_rigid_section_fields_exactly(vehicle, flight, dx, nc):
    """The pressure of the time route, projected with Eq. 10 on the flat panels, gives slender-
    body theory's generalized forces (section load and section rotation's work) of the smooth
    body to round-off for rigid-section fields whose axis displacement is quadratic in x,
    driving and projected: the spreading removes the rings' faceting (the panels' section
    rotation's work is cos^2(pi / n) of the smooth body's for the same lateral load) and the
    sampling of the modes at the panel centroids. Adapter version 1.1, each interval's panels
    carrying its load, missed by 2.8e-4 and 1.0e-3 of the largest A0 entry on these meshes."""
    from scripts.aero.project_forces import project_pressure_on_modes

    mesh = build_surface_mesh(vehicle["geometry"], dx, nc, 6)
    cents = mesh.panel_geometry().centroid_m
    rng = np.random.default_rng(7)
    coefs = rng.normal(size=(3, 3, 2)) * np.array([1.0, 0.1, 0.005])[None, :, None]
    nodes = np.stack([_quadratic_section_field(mesh.nodes_m, c) for c in coefs])
    at_cents = np.stack([_quadratic_section_field(cents, c) for c in coefs])
    adapter = SurrogateAdapter()
    D = np.zeros((3, 3, 3))
    for m in range(3):
        ops = adapter.pressure_operators(mesh, flight, nodes[m])
        for k in range(3):
            D[k][:, m] = project_pressure_on_modes(
                mesh, ops[k][None], np.zeros(1), nodes[m], at_cents
            )[0]
    A = _continuous_coefficients(vehicle, dx, 6, flight, coefs)
    for k in range(3):
        assert np.abs(D[k] - A[k]).max() < 1e-11 * np.abs(A[k]).max(), k


def test_bad_mesh_and_options_are_refused(surface, flight):
    with pytest.raises(ValueError, match="crossflow_cdc"):
        SurrogateAdapter(crossflow_cdc=-1.0)
    adapter = SurrogateAdapter()
    t = 1e-3 * np.arange(10)
    with pytest.raises(ValueError, match="motion.field_m"):
        adapter.unsteady(
            surface,
            flight,
            PrescribedMotion(np.zeros((3, 3)), t, t),
            SteadySolution(np.zeros(surface.n_panels)),
        )


def _spheroid_mesh(length=10.0, tau=0.1, n=200, nc=32):
    from cfd_adapters.contract import SurfaceMesh

    a, b = length / 2, tau * length / 2
    x = a * (1 - np.cos(np.linspace(0, np.pi, n + 1)))
    r = b * np.sqrt(np.clip(1 - ((x - a) / a) ** 2, 0, None))
    xr, rr = x[1:-1], r[1:-1]
    phi = 2 * np.pi * np.arange(nc) / nc
    ring = np.stack(
        [
            np.repeat(xr, nc),
            (rr[:, None] * np.cos(phi)).ravel(),
            (rr[:, None] * np.sin(phi)).ravel(),
        ],
        axis=1,
    )
    nodes = np.vstack([[[0.0, 0.0, 0.0]], ring, [[length, 0.0, 0.0]]])
    rid = 1 + np.arange(xr.size * nc).reshape(xr.size, nc)
    k, k1 = np.arange(nc), (np.arange(nc) + 1) % nc
    quads = np.stack([rid[:-1, k], rid[:-1, k1], rid[1:, k1], rid[1:, k]], -1).reshape(-1, 4)
    nose = np.stack([np.zeros(nc, int), rid[0, k1], rid[0, k]], -1)
    tail = np.stack([np.full(nc, nodes.shape[0] - 1), rid[-1, k], rid[-1, k1]], -1)
    return SurfaceMesh(nodes, (("quad", quads), ("triangle", np.vstack([nose, tail]))))


def test_steady_cp_of_a_prolate_spheroid_against_potential_flow():
    """Axial potential flow past a prolate spheroid of thickness ratio 0.1: the equator pressure is
    Cp = 1 - (2 / (2 - alpha0))^2 exactly; the line-source surrogate within 5 %."""
    tau = 0.1
    mesh = _spheroid_mesh(tau=tau)
    cp = SurrogateAdapter().steady(mesh, FlightCondition(0.01, 0.0, 3.4, 1.2, 1.0)).cp
    c = mesh.panel_geometry().centroid_m
    e = np.sqrt(1 - tau**2)
    alpha0 = 2 * (1 - e**2) / e**3 * (0.5 * np.log((1 + e) / (1 - e)) - e)
    exact = 1 - (2 / (2 - alpha0)) ** 2
    assert cp[np.abs(c[:, 0] - 5.0) < 0.1].mean() == pytest.approx(exact, rel=0.05)


def test_steady_cp_stays_bounded_at_slope_breaks(surface, flight):
    cp = SurrogateAdapter().steady(surface, flight).cp
    c = surface.panel_geometry().centroid_m
    m2 = flight.mach**2
    assert cp.max() <= 2 / (1.4 * m2) * ((1 + 0.2 * m2) ** 3.5 - 1) + 1e-12
    # ogive-cone (x = 6 m) and cone-cylinder (x = 7 m) junctions: no 1 / distance blow-up
    near = (c[:, 0] > 5.5) & (c[:, 0] < 7.5)
    assert np.abs(cp[near]).max() < 0.5

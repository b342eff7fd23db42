"""Bundled surrogate CFD: linear slender-body theory on the surface mesh (runs in seconds).

It is driven exactly as a CFD code: it sees the surface mesh, the flight condition and the
prescribed surface displacement over time, never modes or GAFs. From the mesh it reads the body
of revolution (its rings of nodes); from the surface displacement it reads the lateral
displacement of the axis a(x, t) (the mean lateral displacement of every ring of nodes:
rigid-section rotations and torsion average out). The pressure on a lateral panel is

    Cp'(x, theta, t) = e_r . P(x, t),
    P = (2 / V^2) [R D^2 a + 2 V R' D a] + (4 eta C_dc |alpha| / (pi V)) W D a,

with D = d/dt + V d/dx, e_r the radial unit vector of the panel, and W = diag(1/2, 1) on the
(y, z) components (linearised viscous crossflow of Allen-Perkins: the pitch plane x-z carries the
full term, the yaw plane half of it). The first term is the apparent-mass section force of
Munk/Lighthill with the axisymmetric source field carried by the moving axis. The base is open:
its panels carry no unsteady pressure (S keeps its base value; the x = L- boundary terms stay).
On the mesh the load is discretised in flux form on the intervals between rings of nodes
(``pressure_operators``): the x-derivative part of the section load telescopes, so the base term
that sets a bending mode's damping is reproduced exactly instead of as a small difference of
interior sums. The pressure is spread over the flat panels so that Eq. 10 on them gives the
smooth body's generalized forces, section load and section rotation's work, exactly for every
axis displacement quadratic over three intervals (the rings' faceting removed).

Steady pressure: a line of sources of strength V S'(x) on the axis, its Prandtl-Glauert potential
phi = -(V / 4 pi) int S'(xi) / sqrt((x - xi)^2 + beta^2 r^2) dxi evaluated on the body (r = R, the
Karman line-source form, which stays bounded at the slope breaks of an ogive-cone-cylinder where
the far-field slender-body expansion blows up), Cp0 = -2 phi_x / V - R'^2, plus the incidence terms
-4 alpha R' cos(theta) + alpha^2 (1 - 4 sin^2 theta), theta from +z; near a sharp tip the linear
theory overshoots, so Cp is limited to the isentropic stagnation value.

Limits (state them to users): lateral slender-body loads are Mach-independent at leading order.
Against 3-D Euler (SU2 8.1, Vega-like body, the paper's flight point) the open-base form agreed
within about 5 % for omega <= 50 rad/s; above about 60 rad/s Euler's Re E_11 falls below it (about
30 % at 125 rad/s) and Im E_11 grows about twice as negative (compressible lag, acoustic
radiation). The surrogate is exact for its own theory, not for Euler.

The exact frequency response of that theory, E(s) = A0 + A1 s + A2 s^2 for given surface fields,
is computed independently of the time stepping (Gauss quadrature of the closed form on a spline of
the ring data) and serves as the verification reference. Time derivatives of the prescribed
motion are central differences, so the exact discrete response replaces i omega by
i sin(omega dt) / dt (and omega^2 by (2 sin(omega dt / 2) / dt)^2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfd_adapters import surrogate_compressible as _compressible
from cfd_adapters.contract import (
    CFDAdapter,
    FlightCondition,
    PrescribedMotion,
    SteadySolution,
    SurfaceMesh,
    UnsteadySolution,
    panel_geometry,
)

_BASE_NORMAL_COS = np.cos(np.radians(1.0))

# the theories of the lateral loads (cfd.options.surrogate.theory); steady Cp is common to both
THEORIES = ("slender_body", _compressible.THEORY)


@dataclass(frozen=True)
class SurfaceBands:
    """Axial bands of lateral panels (panels sharing one centroid station)."""

    lateral: np.ndarray  # (n_panels,) bool
    band_of_panel: np.ndarray  # (n_panels,) int, -1 for base panels
    x_m: np.ndarray  # (n_bands,)
    radius_m: np.ndarray  # (n_bands,)
    slope: np.ndarray  # (n_bands,) dR/dx
    e_r: np.ndarray  # (n_panels, 2) radial unit vector (y, z) of each panel centroid
    weights: np.ndarray  # (n_panels,) area weight of the panel within its band


def _panel_radius_and_slope(surface: SurfaceMesh):
    """Body radius at the centroid station and dR/dx of every panel, from its nodes."""
    r_all, s_all = [], []
    nodes = surface.nodes_m
    r_node = np.hypot(nodes[:, 1], nodes[:, 2])
    for _, cells in surface.blocks:
        x = nodes[cells, 0]
        r = r_node[cells]
        xmax = x.max(axis=1, keepdims=True)
        xmin = x.min(axis=1, keepdims=True)
        hi = np.isclose(x, xmax, rtol=0, atol=1e-9)
        lo = np.isclose(x, xmin, rtol=0, atol=1e-9)
        r_hi = (r * hi).sum(1) / hi.sum(1)
        r_lo = (r * lo).sum(1) / lo.sum(1)
        dx = (xmax - xmin)[:, 0]
        with np.errstate(invalid="ignore", divide="ignore"):
            slope = np.where(dx > 0, (r_hi - r_lo) / dx, 0.0)
        r_all.append(r.mean(axis=1))
        s_all.append(slope)
    return np.concatenate(r_all), np.concatenate(s_all)


def _lateral_panels(geom) -> tuple[np.ndarray, np.ndarray]:
    """The lateral panels (normal not along the axis) and the radial unit vector (y, z) of
    every panel centroid (zero on the base)."""
    lateral = geom.normal[:, 0] < _BASE_NORMAL_COS
    c = geom.centroid_m
    rc = np.hypot(c[:, 1], c[:, 2])
    if np.any(rc[lateral] <= 0):
        raise ValueError(
            "surrogate: a lateral panel centroid lies on the axis; the surrogate needs a "
            "body-of-revolution surface mesh about the x axis"
        )
    e_r = np.zeros((c.shape[0], 2))
    e_r[lateral] = c[lateral, 1:] / rc[lateral, None]
    return lateral, e_r


def surface_bands(surface: SurfaceMesh) -> SurfaceBands:
    geom = surface.panel_geometry()
    lateral, e_r = _lateral_panels(geom)
    c = geom.centroid_m
    length = np.ptp(surface.nodes_m[:, 0])
    key = np.round(c[:, 0] / (1e-7 * length)).astype(np.int64)
    keys, inv = np.unique(key[lateral], return_inverse=True)
    band = np.full(surface.n_panels, -1)
    band[lateral] = inv
    r_p, slope_p = _panel_radius_and_slope(surface)
    nb = keys.size
    area = geom.area_m2
    wsum = np.bincount(inv, weights=area[lateral], minlength=nb)
    weights = np.zeros(surface.n_panels)
    weights[lateral] = area[lateral] / wsum[inv]
    x_b = np.bincount(inv, weights=weights[lateral] * c[lateral, 0], minlength=nb)
    r_b = np.bincount(inv, weights=weights[lateral] * r_p[lateral], minlength=nb)
    s_b = np.bincount(inv, weights=weights[lateral] * slope_p[lateral], minlength=nb)
    # a band must go all the way round the axis, else its lateral mean is not the axis motion
    resid = np.abs(
        np.stack(
            [
                np.bincount(inv, weights=weights[lateral] * e_r[lateral, i], minlength=nb)
                for i in (0, 1)
            ]
        )
    ).max()
    if resid > 1e-6:
        raise ValueError(
            "surrogate: the lateral panels do not form closed rings about the x axis "
            f"(ring imbalance {resid:.1e}); give a ring-structured body-of-revolution mesh"
        )
    return SurfaceBands(lateral, band, x_b, r_b, s_b, e_r, weights)


def _band_lateral_mean(bands: SurfaceBands, field_panels: np.ndarray) -> np.ndarray:
    """Area-weighted band mean of the lateral (y, z) part of a panel field: (n_bands, 2)."""
    lat = bands.lateral
    w = bands.weights[lat]
    inv = bands.band_of_panel[lat]
    nb = bands.x_m.size
    return np.stack(
        [np.bincount(inv, weights=w * field_panels[lat, i], minlength=nb) for i in (1, 2)],
        axis=1,
    )


class _RingIntervals:
    """The lateral surface as intervals between consecutive rings of nodes.

    Every lateral panel belongs to the interval its nodes span; per interval the Gauss points
    of the axial integrals (R linear between rings, S = pi R^2 there) and what a pressure
    Cp = p . e_r on its panels does in Eq. 10 with a rigid-section field, Psi = (-a'(x) . (y, z),
    a(x)): sum_k Cp_k A_k . Psi(centroid_k) = (B0 p) . a(c) + (B1 p) . a'(c) + (B2 p) . a''(c)
    for a field quadratic over the interval (c its panels' mean centroid station, xi_k = x_k - c):
        B0 = sum A_lat e_r^T,  B1 = sum (xi A_lat - A_x y_c) e_r^T,
        B2 = sum (xi^2 / 2 A_lat - xi A_x y_c) e_r^T
    (A_lat, A_x the lateral and axial parts of a panel's area vector, y_c its centroid's (y, z)).
    On a ring of n flat panels B1 = kappa B0, kappa = cos^2(pi / n) R R' (R mid-interval), where
    the smooth body has R R': whatever the pressure around the ring, the panels' ratio of section
    rotation's work to lateral load is the faceted one. So each interval's load alone cannot be
    right for both; the spreading matrix W (``panel_cp``) takes the a' and a'' terms to the
    neighbouring intervals' a through three-point derivatives D1, D2 at the stations c (exact for
    quadratics).
    """

    N_GAUSS = 4  # the moment integrals are of degree 7

    def __init__(self, surface: SurfaceMesh):
        xr, rr, groups = surface_rings(surface, return_nodes=True)
        geom = surface.panel_geometry()
        lateral, e_r = _lateral_panels(geom)
        x_lo = np.concatenate(
            [surface.nodes_m[cells, 0].min(axis=1) for _, cells in surface.blocks]
        )
        x_hi = np.concatenate(
            [surface.nodes_m[cells, 0].max(axis=1) for _, cells in surface.blocks]
        )
        tol = 1e-7 * np.ptp(surface.nodes_m[:, 0])
        interval = np.searchsorted(xr, x_lo[lateral] + tol) - 1
        ok = (interval >= 0) & (interval < xr.size - 1)
        ok[ok] &= x_hi[lateral][ok] <= xr[interval[ok] + 1] + tol
        if not ok.all():
            raise ValueError(
                "surrogate: a lateral panel spans more than one interval between rings of "
                "nodes; give a ring-structured body-of-revolution mesh"
            )
        e_r = e_r[lateral]
        av = geom.area_vector_m2[lateral]
        n_int = xr.size - 1
        self.x, self.r = xr, rr
        self.ring_nodes = np.concatenate(groups)
        self.node_ring = np.repeat(np.arange(xr.size), [g.size for g in groups])
        self.s_ring = np.pi * rr**2
        self.lateral, self.interval, self.e_r = lateral, interval, e_r
        self.n_panels = surface.n_panels
        g, gw = np.polynomial.legendre.leggauss(self.N_GAUSS)
        self.h = np.diff(xr)
        self.slope = np.diff(rr) / self.h
        self.t = 0.5 * (g + 1.0)  # (n_gauss,) on [0, 1]
        self.weights = 0.5 * self.h[:, None] * gw[None, :]
        self.r_gauss = rr[:-1, None] + np.diff(rr)[:, None] * self.t[None, :]
        self.s_gauss = np.pi * self.r_gauss**2
        # Eq. 10 of a rigid-section field on these panels: what the pressure p . e_r of interval
        # i does with the field's a, a', a'' at the interval's station c_i (module docstring)
        cent = geom.centroid_m[lateral]
        area = geom.area_m2[lateral]
        self.c = np.bincount(interval, weights=area * cent[:, 0], minlength=n_int) / np.bincount(
            interval, weights=area, minlength=n_int
        )
        xi = cent[:, 0] - self.c[interval]
        lat, ax = av[:, 1:], av[:, :1] * cent[:, 1:]
        b = np.zeros((3, n_int, 2, 2))
        for k, v in enumerate(
            (lat, xi[:, None] * lat - ax, 0.5 * xi[:, None] ** 2 * lat - xi[:, None] * ax)
        ):
            np.add.at(b[k], interval, v[:, :, None] * e_r[:, None, :])
        scale = np.abs(b[0]).max(axis=(1, 2))
        if np.any(np.abs(np.linalg.det(b[0])) <= 1e-6 * scale**2):
            raise ValueError(
                "surrogate: the lateral panels between two rings do not go round the axis; "
                "give a ring-structured body-of-revolution mesh"
            )
        d1, d2 = _three_point_derivatives(self.c)
        w = np.einsum("ij,ikl->jkil", d1, b[1]) + np.einsum("ij,ikl->jkil", d2, b[2])
        w[np.arange(n_int), :, np.arange(n_int), :] += b[0]
        # banded (the stencils reach two intervals): its diagonals in solve_banded's layout
        w = w.reshape(2 * n_int, 2 * n_int)
        self.band = 5
        rows, cols = np.nonzero(w)
        if np.abs(rows - cols).max() > self.band:
            raise AssertionError("surrogate: spreading matrix wider than its stencils")
        self.w_banded = np.zeros((2 * self.band + 1, 2 * n_int))
        self.w_banded[self.band + rows - cols, cols] = w[rows, cols]
        self.d1, self.d2 = d1, d2

    def ring_mean(self, field_m) -> np.ndarray:
        """Lateral (y, z) mean of a node field on every ring: the axis displacement (n_rings, 2)."""
        f = np.asarray(field_m)[self.ring_nodes, 1:]
        n = self.x.size
        return (
            np.stack(
                [np.bincount(self.node_ring, weights=f[:, k], minlength=n) for k in (0, 1)], axis=1
            )
            / np.bincount(self.node_ring, minlength=n)[:, None]
        )

    def ring_slope(self, a) -> np.ndarray:
        return np.gradient(a, self.x, axis=0, edge_order=2)

    def moment_weights(self):
        """The weights omega_k(x) of the theory's interval moments T_k = int l omega_k dx, k = 0,
        1, 2, of a rigid-section field's n . Psi = (a + R R' a') . e_r expanded about c_i
        (xi = x - c_i): omega_0 = 1, omega_1 = xi + R R', omega_2 = xi^2 / 2 + R R' xi. Returns
        omega and d omega / dx at the Gauss points (3, n_int, n_gauss), omega at the interval's
        lower and upper ring (3, n_int) each."""
        sl = self.slope[:, None]

        def at(x, r):
            xi = x - self.c[:, None]
            rr1 = r * sl
            om = np.stack([np.ones_like(xi), xi + rr1, 0.5 * xi**2 + rr1 * xi])
            dom = np.stack([np.zeros_like(xi), 1.0 + sl**2 + 0 * xi, xi * (1.0 + sl**2) + rr1])
            return om, dom

        xq = self.x[:-1, None] + self.h[:, None] * self.t[None, :]
        om, dom = at(xq, self.r_gauss)
        om_lo = at(self.x[:-1, None], self.r[:-1, None])[0][..., 0]
        om_hi = at(self.x[1:, None], self.r[1:, None])[0][..., 0]
        return om, dom, om_lo, om_hi

    def hermite(self, a, a1):
        """Cubic Hermite of ring values a and ring slopes a1 on every interval: values and
        x-derivatives at the Gauss points, each (n_int, n_gauss, 2)."""
        t = self.t[None, :, None]
        h = self.h[:, None, None]
        y0, y1 = a[:-1, None, :], a[1:, None, :]
        d0, d1 = a1[:-1, None, :] * h, a1[1:, None, :] * h
        h00, h10, h01, h11 = (
            2 * t**3 - 3 * t**2 + 1,
            t**3 - 2 * t**2 + t,
            -2 * t**3 + 3 * t**2,
            t**3 - t**2,
        )
        val = h00 * y0 + h10 * d0 + h01 * y1 + h11 * d1
        g00, g10, g01, g11 = (
            6 * t**2 - 6 * t,
            3 * t**2 - 4 * t + 1,
            -6 * t**2 + 6 * t,
            3 * t**2 - 2 * t,
        )
        der = (g00 * y0 + g10 * d0 + g01 * y1 + g11 * d1) / h
        return val, der

    def panel_cp(self, moments) -> np.ndarray:
        """Cp = p . e_r on every lateral panel from the theory's interval moments T_k of one or
        several loads (n_loads, 3, n_int, 2): p solves W p = T0 + D1^T T1 + D2^T T2 (see
        ``pressure_operators``). Returns (n_loads, n_panels)."""
        from scipy.linalg import solve_banded  # here: the adapter is imported at parse time

        t = moments[:, 0] + self.d1.T @ moments[:, 1] + self.d2.T @ moments[:, 2]
        n = t.shape[0]
        p = solve_banded((self.band, self.band), self.w_banded, t.reshape(n, -1).T)
        p = p.T.reshape(n, -1, 2)
        cp = np.zeros((n, self.n_panels))
        cp[:, self.lateral] = (p[:, self.interval] * self.e_r[None]).sum(axis=2)
        return cp


def _three_point_derivatives(c: np.ndarray):
    """(D1, D2), each (n, n): first and second derivative at the points c of the quadratic
    through each point and its two neighbours (one-sided at the ends); exact for quadratics."""
    n = c.size
    if n < 3:
        raise ValueError("surrogate: the lateral surface needs at least 3 intervals between rings")
    i = np.arange(n)
    lo = np.clip(i - 1, 0, n - 3)
    idx = lo[:, None] + np.arange(3)[None, :]  # (n, 3) stencil points
    z = c[idx]
    x = c[:, None]
    d1 = np.zeros((n, n))
    d2 = np.zeros((n, n))
    for j in range(3):
        o = [m for m in range(3) if m != j]
        den = (z[:, j] - z[:, o[0]]) * (z[:, j] - z[:, o[1]])
        d1[i, idx[:, j]] = ((x[:, 0] - z[:, o[0]]) + (x[:, 0] - z[:, o[1]])) / den
        d2[i, idx[:, j]] = 2.0 / den
    return d1, d2


class SurrogateAdapter(CFDAdapter):
    """Linear slender-body surrogate (see the module docstring for its theory and limits).

    Options: ``crossflow_eta`` (Allen-Perkins eta, default 0.65), ``crossflow_cdc`` (crossflow
    drag coefficient of the circular section, default 0.35: supercritical at the paper's flight
    point, crossflow Reynolds number about 7e5 on 3 m) and ``theory`` of the lateral loads:
    ``slender_body`` (default, this module's docstring) or ``compressible_potential`` (a line
    of acoustic doublets with a convected wake: cfd_adapters/surrogate_compressible.py and
    docs/surrogate.md). Steady Cp is the same in both.
    """

    name = "surrogate"
    # 1.2: the slender-body time route's pressure spread so that Eq. 10 on the flat panels gives
    # the smooth body's section load and section rotation's work (pressure_operators);
    # 1.1: in flux form on the ring intervals, each interval's panels carrying its load;
    # 1.0 took finite differences of band means at the panel centroids
    version = "1.2"

    def __init__(
        self,
        crossflow_eta: float = 0.65,
        crossflow_cdc: float = 0.35,
        theory: str = "slender_body",
        **options,
    ):
        if options:
            raise ValueError(
                f"cfd.options.surrogate: unknown keys {sorted(options)}; known: crossflow_cdc, "
                "crossflow_eta, theory"
            )
        for key, v in (("crossflow_eta", crossflow_eta), ("crossflow_cdc", crossflow_cdc)):
            if not (isinstance(v, (int, float)) and v >= 0):
                raise ValueError(f"cfd.options.surrogate.{key} = {v!r}: must be a number >= 0")
        if theory not in THEORIES:
            raise ValueError(
                f"cfd.options.surrogate.theory = {theory!r}: use one of {', '.join(THEORIES)}"
            )
        super().__init__(crossflow_eta=crossflow_eta, crossflow_cdc=crossflow_cdc, **options)
        self.eta = float(crossflow_eta)
        self.cdc = float(crossflow_cdc)
        self.theory = theory
        if theory != "slender_body":
            self.options["theory"] = theory
            self.version = f"{type(self).version}+{theory}"

    @classmethod
    def resources(cls, kind: str, **options) -> dict:
        return {"threads": 1, "mpi_tasks": 1, "mem_mb": 2000, "runtime_min": 10}

    @classmethod
    def runs_in_seconds(cls, **options) -> bool:
        """A forced run of the default mesh takes about 0.05 s (a point's 8 runs 0.4 s in one
        job, cProfile), less than a job's start-up (about 1 s of Python imports)."""
        return True

    @classmethod
    def mirror_symmetric(cls, **options) -> bool:
        """Its loads are ring by ring on the surface mesh: symmetric on a symmetric mesh."""
        return True

    @classmethod
    def exact_history(cls, **options) -> bool:
        """Both theories give every step's Cp in closed form from the motion's samples (one
        matrix product; the compressible route's transfer functions on the record's FFT grid):
        no inner iterations, no residual, so the stored record may keep one step in n
        (motion.store_every)."""
        return True

    def _crossflow(self, flight: FlightCondition) -> np.ndarray:
        """Coefficient vector (y, z) of W D a in P, 4 eta C_dc |alpha| / (pi V) * diag(1/2, 1)."""
        c = 4.0 * self.eta * self.cdc * abs(flight.alpha_rad) / (np.pi * flight.speed_m_s)
        return c * np.array([0.5, 1.0])

    # ------------------------------------------------------------------ steady
    def steady(self, surface: SurfaceMesh, flight: FlightCondition) -> SteadySolution:
        bands = surface_bands(surface)
        beta = np.sqrt(max(1.0 - flight.mach**2, 1e-6))
        # line sources of strength V S'(xi) on the axis (S' constant between rings), their
        # Prandtl-Glauert potential evaluated on the body, r = R: each interval integrates in
        # closed form, int (x - xi) / ((x - xi)^2 + (beta R)^2)^(3/2) dxi = [1 / sqrt(...)]
        xr, rr = surface_rings(surface)
        ds = np.diff(np.pi * rr**2) / np.diff(xr)
        xb, rb = bands.x_m, bands.radius_m
        a2 = (beta * rb[:, None]) ** 2
        inv = 1.0 / np.sqrt((xb[:, None] - xr[None, :]) ** 2 + a2)
        phix_over_v = ((inv[:, 1:] - inv[:, :-1]) * ds[None, :]).sum(axis=1) / (4.0 * np.pi)
        cp0_band = -2.0 * phix_over_v - bands.slope**2
        cp = np.zeros(surface.n_panels)
        lat = bands.lateral
        b = bands.band_of_panel[lat]
        cos_t = bands.e_r[lat, 1]  # theta from +z (leeward)
        sin_t = bands.e_r[lat, 0]
        a = flight.alpha_rad
        cp[lat] = cp0_band[b] - 4.0 * a * bands.slope[b] * cos_t + a**2 * (1.0 - 4.0 * sin_t**2)
        # linear theory overshoots at a sharp tip: never above the isentropic stagnation value
        m2 = flight.mach**2
        cp_stag = 2.0 / (1.4 * m2) * ((1.0 + 0.2 * m2) ** 3.5 - 1.0)
        np.minimum(cp, cp_stag, out=cp)
        # base pressure is outside slender-body theory: free-stream value; it cancels in the GAF
        return SteadySolution(cp=cp, history={}, converged=True)

    # ---------------------------------------------------------------- unsteady
    def pressure_operators(self, surface: SurfaceMesh, flight: FlightCondition, field_m):
        """Per-panel Cp per unit q, q_dot and q_ddot of a surface displacement field.

        Returns (P0, P1, P2), each (n_panels,), so that Cp'(t) = P0 q + P1 q_dot + P2 q_ddot.

        Discretised in flux form on the ring intervals of the mesh (see ``_RingIntervals``): the
        theory's lateral load per length is l = (2 / V^2) D (S D a) + pi R W D a, with a(x) the
        ring means of the field (the axis displacement), a cubic Hermite on each interval through
        a_i and the ring-node derivatives a'_i (second-order differences). Its work on a
        rigid-section field Psi_n of the smooth body, int l . (a_n + R R' a_n') dx, is taken per
        interval as the moments T_k = int l omega_k dx of a_n's Taylor expansion about the
        interval's station c (omega_0 = 1, omega_1 = xi + R R', omega_2 = xi^2 / 2 + R R' xi,
        xi = x - c), the x-derivative part by parts, [S D a omega] - int S D a omega' (the flux
        form: it telescopes, so the base term [S D a]_L, which sets the damping of a bending
        mode, is kept exactly), by 4-point Gauss (exact for that cubic). The pressure
        Cp = p . e_r of the interval's panels then solves
            W p = T0 + D1^T T1 + D2^T T2,  W = B0 + D1^T B1 + D2^T B2
        (banded), so that Eq. 10 on the flat panels gives the smooth body's generalized force
        exactly for every field quadratic over three intervals (a_n' and a_n'' at the stations
        being their three-point derivatives then): the rings' faceting (the panels' section
        rotation's work is cos^2(pi / n) of the smooth body's for the same lateral load) and
        the sampling of the modes at the panel centroids leave no (pi / n)^2 or O(h^2) error of
        the projection (what remains is O(h^2) of the driving side, the ring slopes a'_i). The
        rigid-section kinematics (sections turning with the axis slope) is that of the
        workflow's beam modes.
        """
        iv = _RingIntervals(surface)
        a = iv.ring_mean(field_m)  # (n_rings, 2)
        a1 = iv.ring_slope(a)
        v = flight.speed_m_s
        w = self._crossflow(flight)
        ah, ah1 = iv.hermite(a, a1)  # (n_int, n_gauss, 2) values and slopes at the Gauss points
        om, dom, om_lo, om_hi = iv.moment_weights()  # (3, n_int, n_gauss) and (3, n_int)
        wq = iv.weights[None, :, :, None]
        s_q, r_q = iv.s_gauss[None, :, :, None], iv.r_gauss[None, :, :, None]
        om, dom = om[..., None], dom[..., None]

        def quad(g):
            return (wq * g).sum(axis=2)  # (3, n_int, 2)

        def ends(g_ring):  # [g omega] over every interval, g given at the rings (n_rings, 2)
            return om_hi[..., None] * g_ring[None, 1:] - om_lo[..., None] * g_ring[None, :-1]

        sa, sa1 = iv.s_ring[:, None] * a, iv.s_ring[:, None] * a1
        m2 = (2.0 / v**2) * quad(s_q * ah * om)
        m1 = (2.0 / v) * (quad(s_q * ah1 * om) + ends(sa) - quad(s_q * ah * dom)) + w * quad(
            np.pi * r_q * ah * om
        )
        m0 = 2.0 * (ends(sa1) - quad(s_q * ah1 * dom)) + v * w * quad(np.pi * r_q * ah1 * om)
        return tuple(iv.panel_cp(np.stack([m0, m1, m2])))

    def unsteady(
        self,
        surface: SurfaceMesh,
        flight: FlightCondition,
        motion: PrescribedMotion,
        steady: SteadySolution,
    ) -> UnsteadySolution:
        if np.ndim(motion.field_m) == 3:
            return self._unsteady_superposed(surface, flight, motion, steady)
        if motion.field_m.shape != (surface.n_nodes, 3):
            raise ValueError(
                f"motion.field_m has shape {motion.field_m.shape}, the surface has "
                f"{surface.n_nodes} nodes: give one 3-D displacement per surface node"
            )
        if self.theory != "slender_body":
            return self._unsteady_compressible(surface, flight, motion, steady)
        # The theory is linear, so the band displacement at step n is a(x) q_n exactly; the
        # whole pressure history is one (n_steps x 3) @ (3 x n_panels) product.
        p0, p1, p2 = self.pressure_operators(surface, flight, motion.field_m)
        q = np.asarray(motion.q, dtype=float)
        dt = motion.dt_s
        qd = np.gradient(q, dt, edge_order=2)
        qdd = np.empty_like(q)
        qdd[1:-1] = (q[2:] - 2.0 * q[1:-1] + q[:-2]) / dt**2
        qdd[0] = (2 * q[0] - 5 * q[1] + 4 * q[2] - q[3]) / dt**2
        qdd[-1] = (2 * q[-1] - 5 * q[-2] + 4 * q[-3] - q[-4]) / dt**2
        cp = np.stack([q, qd, qdd], axis=1) @ np.stack([p0, p1, p2])
        cp += steady.cp[None, :]
        return UnsteadySolution(time_s=np.asarray(motion.time_s), cp=cp, converged=True)

    def _unsteady_superposed(self, surface, flight, motion, steady) -> UnsteadySolution:
        """Several inputs moved at once, x = x0 + sum_m Psi_m q_m(t). Both theories are linear
        in the surface motion, so the unsteady pressure is the sum of each input's, each computed
        by the single-input route (vectorised over panels and steps; the loop is over inputs)."""
        motion.check_nodes(surface.n_nodes)
        zero = SteadySolution(cp=np.zeros_like(steady.cp))
        cp = np.array(steady.cp, dtype=float)[None, :].repeat(motion.time_s.size, axis=0)
        for f, q in zip(motion.fields, motion.q_inputs.T, strict=True):
            one = PrescribedMotion(field_m=f, time_s=motion.time_s, q=q)
            cp += self.unsteady(surface, flight, one, zero).cp
        return UnsteadySolution(time_s=np.asarray(motion.time_s), cp=cp, converged=True)

    # ----------------------------------------------------------- verification
    def frequency_response_coefficients(
        self, surface: SurfaceMesh, flight: FlightCondition, fields_m: np.ndarray, n_gauss: int = 5
    ):
        """Exact A0, A1, A2 of E(s) = A0 + A1 s + A2 s^2 for surface fields (n, n_nodes, 3).

        These are the slender-body theory's, whatever ``theory`` is (for compressible_potential
        they are its limit M -> 0, s -> 0, R / L -> 0).

        E_nm = -(1/q_m) int_S Cp'_m n . Psi_n dS with the pressure of this theory, reduced on each
        ring to a 1-D integral: with a(x) the lateral axis displacement and b(x) the first axial
        harmonic (Psi_x = R b . e_r, from section rotations), n . Psi dS = (a - R R' b) . e_r R
        dtheta dx, so (with S = pi R^2, c_n = a_n - R R' b_n, W the crossflow weights)
            A2 = -(2/V^2) int S a_m . c_n dx
            A1 = -(2/V)   int (2 S a_m' + S' a_m) . c_n dx - int pi R (w a_m) . c_n dx
            A0 = -2       int (S a_m')' . c_n dx           - int pi R V (w a_m') . c_n dx
        which for lateral fields (b = 0) are the closed forms of METHOD.md. Gauss-Legendre
        quadrature on every ring interval, R linear between rings, a(x) a cubic spline of the ring
        means: independent of the panel discretisation used in time stepping.
        """
        rings = surface_rings(surface, return_nodes=True)
        spl, xq, wq, rq, rpq, c = _compressible.ring_quadrature(
            rings, fields_m, surface.nodes_m, n_gauss
        )
        sq = np.pi * rq**2
        s1q = 2.0 * np.pi * rq * rpq
        a = spl(xq)
        a1 = spl(xq, 1)
        a2 = spl(xq, 2)
        v = flight.speed_m_s
        w = self._crossflow(flight)
        wq_ = wq[None, :, None]
        A2 = -(2.0 / v**2) * np.einsum("nqk,mqk->nm", c, sq[None, :, None] * a * wq_)
        A1 = -(2.0 / v) * np.einsum(
            "nqk,mqk->nm", c, (2 * sq[None, :, None] * a1 + s1q[None, :, None] * a) * wq_
        ) - np.einsum("nqk,mqk->nm", c, np.pi * rq[None, :, None] * w * a * wq_)
        A0 = -2.0 * np.einsum(
            "nqk,mqk->nm", c, (sq[None, :, None] * a2 + s1q[None, :, None] * a1) * wq_
        ) - np.einsum("nqk,mqk->nm", c, np.pi * rq[None, :, None] * v * w * a1 * wq_)
        return A0, A1, A2

    def _doublet_line(self, surface: SurfaceMesh, flight: FlightCondition):
        xr, rr = surface_rings(surface)
        return _compressible.DoubletLine(xr, rr, flight.mach, flight.speed_m_s)

    def _unsteady_compressible(self, surface, flight, motion, steady) -> UnsteadySolution:
        """Time route of the compressible theory: band displacement of the moving panels, band
        transfer functions on the FFT grid of the padded record (surrogate_compressible)."""
        bands = surface_bands(surface)
        geom0 = surface.panel_geometry()
        geom1 = panel_geometry(surface.nodes_m, surface.blocks, motion.field_m)
        a = _band_lateral_mean(bands, geom1.centroid_m - geom0.centroid_m)  # (nb, 2)
        line = self._doublet_line(surface, flight)
        p = _compressible.pressure_history(
            line,
            bands.x_m,
            bands.radius_m,
            a,
            self._crossflow(flight),
            motion.dt_s,
            motion.q,
        )  # (n_steps, nb, 2)
        lat = bands.lateral
        b = bands.band_of_panel[lat]
        cp = np.zeros((p.shape[0], surface.n_panels))
        cp[:, lat] = np.einsum("tpk,pk->tp", p[:, b, :], bands.e_r[lat])
        cp += steady.cp[None, :]
        return UnsteadySolution(time_s=np.asarray(motion.time_s), cp=cp, converged=True)

    def frequency_response(self, surface, flight, fields_m, s) -> np.ndarray:
        """Exact E(s) (len(s), n, n) of this theory for the given surface fields.

        slender_body: A0 + A1 s + A2 s^2 (frequency_response_coefficients); compressible_potential:
        the doublet-line solve at every s with ring quadrature (surrogate_compressible), a route
        independent of the time stepping's bands and FFT.
        """
        if self.theory != "slender_body":
            xr, rr, groups = surface_rings(surface, return_nodes=True)
            line = _compressible.DoubletLine(xr, rr, flight.mach, flight.speed_m_s)
            return _compressible.frequency_response(
                line, (xr, rr, groups), fields_m, s, surface.nodes_m, self._crossflow(flight)
            )
        A0, A1, A2 = self.frequency_response_coefficients(surface, flight, fields_m)
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        return A0[None] + s[:, None, None] * A1[None] + (s**2)[:, None, None] * A2[None]


def surface_rings(surface: SurfaceMesh, return_nodes: bool = False):
    """Axial stations of the lateral-surface nodes: x, mean radius (and node indices)."""
    geom = surface.panel_geometry()
    lateral = geom.normal[:, 0] < _BASE_NORMAL_COS
    lat_nodes = []
    start = 0
    for _, cells in surface.blocks:
        m = lateral[start : start + cells.shape[0]]
        lat_nodes.append(cells[m].ravel())
        start += cells.shape[0]
    idx = np.unique(np.concatenate(lat_nodes))
    x = surface.nodes_m[idx, 0]
    length = np.ptp(surface.nodes_m[:, 0])
    key = np.round(x / (1e-7 * length)).astype(np.int64)
    keys, inv = np.unique(key, return_inverse=True)
    r = np.hypot(surface.nodes_m[idx, 1], surface.nodes_m[idx, 2])
    cnt = np.bincount(inv)
    xr = np.bincount(inv, weights=x) / cnt
    rr = np.bincount(inv, weights=r) / cnt
    if not return_nodes:
        return xr, rr
    order = np.argsort(inv, kind="stable")
    groups = np.split(idx[order], np.cumsum(cnt)[:-1])
    return xr, rr, groups

"""Compressible unsteady potential theory of the surrogate: a line of acoustic doublets.

Theory ``compressible_potential`` of :class:`cfd_adapters.surrogate.SurrogateAdapter`.

The lateral (first circumferential harmonic) perturbation potential of the body of revolution,
phi = Phi(x, r) cos(theta) exp(s t), solves the linearised potential equation of the uniform
subsonic stream (sound speed c, V = M c, beta^2 = 1 - M^2)

    lap(phi) - (1 / c^2) (d/dt + V d/dx)^2 phi = 0

with the radiation condition, as a line of acoustic doublets mu(xi) exp(s t) on the axis. The
free-space Green function of that operator (convected, retarded) is

    G(X, rho) = -exp(-kappa (R1 - M X)) / (4 pi R1),  R1 = sqrt(X^2 + beta^2 rho^2),
    kappa = s / (c beta^2),  X = x - xi,

so every axis point acts on the body with the delay tau = (R1 - M X) / (c beta^2) >= rho / c
(the 2-D acoustic problem of each cross-section of the convected frame, coupled along x by the
retarded kernel; no Mach-independent slender-body limit taken). A z-directed doublet has the
first-harmonic potential g = -dG/drho:

    g   = -(beta^2 rho / 4 pi) E (1 + kappa R1) / R1^3,  E = exp(-kappa (R1 - M X)),
    g_r = -(beta^2 / 4 pi) E [(1 + kappa R1) / R1^3 - beta^2 rho^2 Q / R1^5]
    g_x = -(beta^2 rho / 4 pi) E [kappa M (1 + kappa R1) / R1^3 - X Q / R1^5],
    Q = 3 + 3 kappa R1 + (kappa R1)^2

Body: the slender boundary condition of the present theory, Phi_r(x, R(x)) = D a, with a(x) the
lateral axis displacement and D = s + V d/dx, collocated at the doublet nodes (mu piecewise
linear, mu(0) = 0 at the nose, nodes spaced at ``node_spacing`` beta R so the first-kind system
stays well conditioned). Base and wake (open base): behind the base the doublets are shed and
convected with the stream, mu(L + u) = mu(L) exp(-s u / V), the crossflow momentum of the
section leaving the base as a free vortex wake that carries no load (slender-body theory's open
base: S keeps its base value); the base panels carry no unsteady pressure. Surface pressure
(linear, body-fixed points): Cp' = -(2 / V^2) (s Phi + V Phi_x) at r = R, plus the same viscous
crossflow term as the slender-body theory.

Limits: M -> 0, s -> 0 and R / L -> 0 give back slender-body theory (the 2-D crossflow doublet
mu = 2 S D a); at finite thickness the 3-D induction along x is kept. Linear about the free stream:
no transonic pocket, no shock, no separation other than the base. The doublet nodes resolve the
acoustic wavelength up to about omega ~ 8 c beta^2 / ((1 + M) h) (h the node spacing: some
400 rad/s on the default body); above that the time route's pressure history is the discretised
theory, not converged (the GAF band is far below).

Two independent routes share only the kernel above:
- frequency route (:func:`frequency_response`): the axis displacement from a cubic spline of the
  ring-node means, pressure at Gauss points of every ring interval, E by quadrature;
- time route (:func:`pressure_history`): the band means of the panel displacement (as the
  adapter's time stepping reads the moving surface), the transfer function of every band on the
  FFT grid of the zero-padded record, the inverse FFT as the convolution.
"""

from __future__ import annotations

import numpy as np

THEORY = "compressible_potential"

_WAKE_NEAR = 4.0  # base radii of uniformly spaced wake elements
_WAKE_FAR = 300.0  # base radii of wake kept (the kernel falls as 1 / u^3)
# the time route solves the theory up to this multiple of DoubletLine.omega_resolved
EXTRAPOLATE_ABOVE = 2.5


def doublet_kernels(x_minus_xi, rho, kappa, mach: float):
    """(g, g_r, g_x) of a unit z-directed acoustic doublet (first harmonic), broadcasting."""
    b2 = 1.0 - mach**2
    r1 = np.sqrt(x_minus_xi**2 + b2 * rho**2)
    kr = kappa * r1
    e = np.exp(-kappa * (r1 - mach * x_minus_xi))
    inv3 = 1.0 / r1**3
    q = (3.0 + 3.0 * kr + kr**2) / r1**5
    one = (1.0 + kr) * inv3
    c = b2 / (4.0 * np.pi)
    g = -c * rho * e * one
    g_r = -c * e * (one - b2 * rho**2 * q)
    g_x = -c * rho * e * (kappa * mach * one - x_minus_xi * q)
    return g, g_r, g_x


class _Influence:
    """Influence of the doublet unknowns on a fixed point set, geometry precomputed once.

    Every kernel is exp(-s T) (P0 + kappa P1 + kappa^2 P2) with real P_i and delay T; the
    quadrature points of the body elements and of the wake share one list, the wake's convection
    exp(-s u / V) folded into T and its weight into the last node.
    """

    def __init__(self, line: DoubletLine, x_p, r_p, kinds):
        x_p = np.asarray(x_p, dtype=float)[:, None]
        rho = np.asarray(r_p, dtype=float)[:, None]
        m, b2 = line.mach, line.beta2
        xs = line.xi_q[None, :]
        x = x_p - xs
        r1 = np.sqrt(x**2 + b2 * rho**2)
        self.delay = (r1 - m * x) / (line.sound * b2) + line.convect_q[None, :]
        c = b2 / (4.0 * np.pi)
        i3 = 1.0 / r1**3
        self.poly = {}
        if "phi" in kinds:
            self.poly["phi"] = (-c * rho * i3, -c * rho * i3 * r1, None)
        if "phi_r" in kinds:
            q = b2 * rho**2 / r1**2
            self.poly["phi_r"] = (
                -c * i3 * (1.0 - 3.0 * q),
                -c * i3 * r1 * (1.0 - 3.0 * q),
                c * i3 * b2 * rho**2,
            )
        if "phi_x" in kinds:
            self.poly["phi_x"] = (
                3.0 * c * rho * x * i3 / r1**2,
                -c * rho * i3 * (m - 3.0 * x / r1),
                -c * rho * i3 * r1 * (m - x / r1),
            )
        self.weights = line.weights_q  # (n_q, n_unknowns)
        self.sound_beta2 = line.sound * b2

    def matrices(self, s: complex, e=None):
        """Influence matrices at s; ``e`` = exp(-s delay) when the caller has it (a frequency
        grid advances it by one complex product per bin instead of an exponential)."""
        kappa = s / self.sound_beta2
        if e is None:
            e = np.exp(-s * self.delay)
        out = {}
        for name, (p0, p1, p2) in self.poly.items():
            k = p0 + kappa * p1 if p2 is None else p0 + kappa * p1 + kappa**2 * p2
            out[name] = (e * k) @ self.weights
        return out


class DoubletLine:
    """The discretised theory on one body of revolution (rings x, R) at one flight condition."""

    def __init__(
        self,
        x_ring,
        r_ring,
        mach: float,
        speed_m_s: float,
        node_spacing: float = 0.5,
        n_gauss: int = 6,
        min_spacing_m: float | None = None,
    ):
        self.x_ring = np.asarray(x_ring, dtype=float)
        self.r_ring = np.asarray(r_ring, dtype=float)
        self.mach = float(mach)
        self.speed = float(speed_m_s)
        self.sound = self.speed / self.mach
        self.beta2 = 1.0 - self.mach**2
        beta = np.sqrt(self.beta2)
        length = self.x_ring[-1] - self.x_ring[0]
        hmin = 1e-3 * length if min_spacing_m is None else float(min_spacing_m)
        # doublet nodes: spacing node_spacing * beta * R(x) (R taken a little downstream, so
        # the tip node advances), never below hmin; stretched to end on the base
        xs = [self.x_ring[0]]
        while xs[-1] < self.x_ring[-1]:
            r = self.radius(np.array([xs[-1] + hmin]))[0]
            xs.append(xs[-1] + max(node_spacing * beta * r, hmin))
        xs = np.asarray(xs)
        xs = self.x_ring[0] + (xs - xs[0]) * (length / (xs[-1] - xs[0]))
        self.x_node = xs
        self.x_coll = xs[1:]  # mu(nose) = 0: one unknown and one collocation point per node
        self.r_coll = self.radius(self.x_coll)
        n_un = self.x_coll.size
        # highest frequency whose upstream acoustic wavelength spans 3 node intervals
        self.omega_resolved = (
            2.0 * np.pi * self.sound * self.beta2 / ((1.0 + self.mach) * 3.0 * np.diff(xs).max())
        )
        g, gw = np.polynomial.legendre.leggauss(n_gauss)
        h = np.diff(xs)
        t = 0.5 * (g + 1.0)
        xq = (xs[:-1, None] + h[:, None] * t[None, :]).ravel()
        wq = (0.5 * h[:, None] * gw[None, :]).ravel()
        el = np.repeat(np.arange(h.size), n_gauss)
        tq = np.tile(t, h.size)
        w_body = np.zeros((xq.size, n_un + 1))
        w_body[np.arange(xq.size), el] = wq * (1.0 - tq)
        w_body[np.arange(xq.size), el + 1] += wq * tq
        rb = self.r_ring[-1]
        u = np.concatenate(
            [
                np.linspace(0.0, _WAKE_NEAR * rb, 41),
                np.geomspace(_WAKE_NEAR * rb, _WAKE_FAR * rb, 81)[1:],
            ]
        )
        hu = np.diff(u)
        uq = (u[:-1, None] + hu[:, None] * t[None, :]).ravel()
        uw = (0.5 * hu[:, None] * gw[None, :]).ravel()
        w_wake = np.zeros((uq.size, n_un + 1))
        w_wake[:, -1] = uw  # mu(L + u) = mu(L) exp(-s u / V): hangs on the base node
        self.xi_q = np.concatenate([xq, xs[-1] + uq])
        self.convect_q = np.concatenate([np.zeros(xq.size), uq / self.speed])
        self.weights_q = np.vstack([w_body, w_wake])[:, 1:]
        self._coll = _Influence(self, self.x_coll, self.r_coll, ("phi_r",))

    def radius(self, x):
        return np.interp(x, self.x_ring, self.r_ring)

    def evaluator(self, x_eval, r_eval) -> _Influence:
        """Precomputed influence on the points where the pressure is wanted."""
        return _Influence(self, x_eval, r_eval, ("phi", "phi_x"))

    def pressure(self, s: complex, dh_coll, ev: _Influence, phases=None):
        """Phi-part of the section pressure at the evaluator's points for the normal wash D a
        given at the collocation points: P = -(2 / V^2) (s Phi + V Phi_x), shape
        (n_points,) + dh_coll.shape[1:]. dh_coll: (n_coll, ...) complex. ``phases``: the pair
        exp(-s delay) of the collocation and evaluation points, if known."""
        e_c, e_e = (None, None) if phases is None else phases
        kr = self._coll.matrices(s, e_c)["phi_r"]
        mu = np.linalg.solve(kr, dh_coll.reshape(self.x_coll.size, -1))
        k = ev.matrices(s, e_e)
        p = -(2.0 / self.speed**2) * (s * (k["phi"] @ mu) + self.speed * (k["phi_x"] @ mu))
        return p.reshape((k["phi"].shape[0],) + dh_coll.shape[1:])


def _interp_extrap(x_new, x, y):
    """Piecewise-linear interpolation along axis 0 with linear extrapolation at both ends."""
    idx = np.clip(np.searchsorted(x, x_new) - 1, 0, x.size - 2)
    t = (x_new - x[idx]) / (x[idx + 1] - x[idx])
    t = t.reshape((-1,) + (1,) * (y.ndim - 1))
    return y[idx] * (1.0 - t) + y[idx + 1] * t


def ring_quadrature(rings, fields_m, nodes_m, n_gauss):
    """What both theories' frequency routes integrate over the lateral surface, from the ring
    data (independent of the panels of the time stepping): the cubic spline of the ring means
    a(x) of the fields (n_f, n_rings, 2), the Gauss-Legendre points xq and weights wq of every
    ring interval, R and R' there (R linear between rings), and the weight field
    c = a - R R' b of the projection, b the rings' first circumferential harmonic of the
    axial field (linear between rings).
    """
    xr, rr, ring_nodes = rings
    fields_m = np.asarray(fields_m, dtype=float)
    n_f = fields_m.shape[0]
    a_ring = np.zeros((n_f, xr.size, 2))
    b_ring = np.zeros((n_f, xr.size, 2))
    for j, idx in enumerate(ring_nodes):
        a_ring[:, j, :] = fields_m[:, idx, 1:].mean(axis=1)
        r = np.hypot(nodes_m[idx, 1], nodes_m[idx, 2])
        if rr[j] > 0 and idx.size >= 3:
            er = nodes_m[idx, 1:] / r[:, None]
            b_ring[:, j, :] = (2.0 / (idx.size * rr[j])) * np.einsum(
                "fi,ik->fk", fields_m[:, idx, 0], er
            )
    g, gw = np.polynomial.legendre.leggauss(n_gauss)
    h = np.diff(xr)
    xq = (xr[:-1, None] + 0.5 * h[:, None] * (g[None, :] + 1.0)).ravel()
    wq = (0.5 * h[:, None] * gw[None, :]).ravel()
    seg = np.repeat(np.arange(h.size), n_gauss)
    slope = np.diff(rr) / h
    rq = rr[seg] + slope[seg] * (xq - xr[seg])
    rpq = slope[seg]
    from scipy.interpolate import CubicSpline  # here: the adapter is imported at parse time

    spl = CubicSpline(xr, a_ring, axis=1)
    b = (
        b_ring[:, seg, :]
        + (b_ring[:, seg + 1, :] - b_ring[:, seg, :]) * ((xq - xr[seg]) / h[seg])[None, :, None]
    )
    c = spl(xq) - (rq * rpq)[None, :, None] * b
    return spl, xq, wq, rq, rpq, c


def frequency_response(line: DoubletLine, rings, fields_m, s, nodes_m, crossflow, n_gauss=3):
    """E(s) (len(s), n, n) of the theory for surface fields (n, n_nodes, 3).

    rings: (x, R, node index groups) of the lateral surface, as ``surrogate.surface_rings`` gives
    them.
    E_nm = -int pi R P_m . c_n dx with c_n = a_n - R R' b_n (see the slender-body route).
    """
    spl, xq, wq, rq, rpq, c = ring_quadrature(rings, fields_m, nodes_m, n_gauss)
    n_f = c.shape[0]
    a_q, a1_q = spl(xq), spl(xq, 1)
    a_c = np.moveaxis(spl(line.x_coll), 0, 1)  # (n_coll, n_f, 2)
    a1_c = np.moveaxis(spl(line.x_coll, 1), 0, 1)
    v = line.speed
    w = np.asarray(crossflow)[None, None, :]
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    out = np.empty((s.size, n_f, n_f), dtype=complex)
    ev = line.evaluator(xq, rq)
    for i, si in enumerate(s):  # one solve per frequency, vectorised over points and fields
        p = line.pressure(si, si * a_c + v * a1_c, ev)  # (nq, n_f, 2)
        p = np.moveaxis(p, 0, 1) + w * (si * a_q + v * a1_q)
        out[i] = -np.einsum("nqk,mqk->nm", c, p * (np.pi * rq * wq)[None, :, None])
    return out


def pressure_history(line, x_band, r_band, a_band, crossflow, dt, q, tol=1e-12):
    """Band pressure vectors P(t) (n_steps, n_bands, 2) of the motion a_band(x) q(t).

    The band transfer function H_b(i omega) of the theory, on the FFT grid of the record
    zero-padded to at least twice its length, times the rfft of q; the inverse FFT is the
    (circular, wrap-free by the padding) convolution. H is solved on every bin up to
    ``extrapolate_above`` times ``line.omega_resolved`` and continued linearly above (its
    high-frequency form, the acoustic piston, grows as omega; the doublet nodes stop resolving
    the acoustic wavelength there); bins where |Q| < tol * max |Q| from there on up are dropped.
    """
    q = np.asarray(q, dtype=float)
    n = q.size
    n_pad = 1 << int(np.ceil(np.log2(2 * n + 16)))
    qf = np.fft.rfft(q, n_pad)
    omega = 2.0 * np.pi * np.fft.rfftfreq(n_pad, dt)
    mag = np.abs(qf)
    n_bins = int(np.nonzero(mag > tol * mag.max())[0].max()) + 1 if mag.max() > 0 else 1
    n_solve = min(
        n_bins, max(3, int(np.count_nonzero(omega <= EXTRAPOLATE_ABOVE * line.omega_resolved)))
    )
    v = line.speed
    a1 = np.gradient(a_band, x_band, axis=0, edge_order=2)
    a_c = _interp_extrap(line.x_coll, x_band, a_band)
    a1_c = _interp_extrap(line.x_coll, x_band, a1)
    w = np.asarray(crossflow)[None, :]
    ev = line.evaluator(x_band, r_band)
    spec = np.zeros((n_pad // 2 + 1, x_band.size, 2), dtype=complex)
    # exp(-i omega_k delay) on the uniform grid omega_k = k d_omega: one product per bin
    step = [np.exp(-1j * omega[1] * inf.delay) for inf in (line._coll, ev)]
    phase = [np.ones_like(st) for st in step]
    for k in range(n_solve):  # one solve per frequency bin, vectorised over the bands
        s = 1j * omega[k]
        spec[k] = line.pressure(s, s * a_c + v * a1_c, ev, phase)
        phase = [ph * st for ph, st in zip(phase, step, strict=True)]
    if n_bins > n_solve:
        slope = (spec[n_solve - 1] - spec[n_solve - 2]) / (omega[n_solve - 1] - omega[n_solve - 2])
        spec[n_solve:n_bins] = (
            spec[n_solve - 1] + slope * (omega[n_solve:n_bins] - omega[n_solve - 1])[:, None, None]
        )
    s = 1j * omega[:n_bins, None, None]
    spec[:n_bins] += w[None] * (s * a_band[None] + v * a1[None])
    spec[:n_bins] *= qf[:n_bins, None, None]
    return np.fft.irfft(spec, n_pad, axis=0)[:n]

"""Step: the figures of the aero stage at one CFD point (the paper's Figs. 2, 9, 10 and 11-13).

- the pulse q(t) of the forced runs and its spectrum |Q|/max|Q| against k, with the band limit
  k_max and the pulse floor (Fig. 2);
- per driving mode m, the generalized-force histories e_n^(m)(t) / q_D on every mode n (Fig. 9);
- per GAF row n, Re and Im of E_nm(i k) against k for every column m, with the band limit
  (Fig. 10);
- maps of the band integral int_0^k_max |E_nm(i k)| dk of the in-plane (pitch-pitch),
  out-of-plane (yaw-yaw) and cross (pitch-yaw, yaw-pitch) entries (Figs. 11-13).
The modes on the surface (Fig. 5) are scripts/figures/modes_on_surface_figure.py's.

Units are those of :mod:`scripts.common.artefacts`: q is the modal coordinate (dimensionless, modes
of unit modal mass), forces are per unit dynamic pressure (e_n / q_D, m^3), E is in m^3 per unit
modal coordinate, and the reduced frequency is k = omega L_ref / V (dimensionless), L_ref and V
those stored with the GAF. The in-plane modes are the pitch-plane modes (x-z, the wind plane),
the out-of-plane modes the yaw-plane ones (x-y), as in the modes artefact's ``plane``; modes with
no plane (axial, torsion) are in no map. The plotting functions take the artefacts, write the PNG
and return the matplotlib Figure. (No ``from __future__`` import: Snakemake puts its preamble
above a script's first line.)
"""

import logging
import math

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from scripts.common.artefacts import GAF, ModalForces  # noqa: E402
from scripts.common.figure_file import (  # noqa: E402
    colorbar_beside,
    flight_text,
    legend_below,
    line_colours,
    place_axes,
    top_axis,
)
from scripts.common.figure_file import save_png as _save  # noqa: E402

log = logging.getLogger(__name__)

PLANE_NAMES = {"pitch": "in-plane (pitch, x-z)", "yaw": "out-of-plane (yaw, x-y)"}
#: the three maps of Figs. 11-13: (rows' plane, columns' plane) of each panel
MAP_BLOCKS = {
    "in_plane": [("pitch", "pitch")],
    "out_of_plane": [("yaw", "yaw")],
    "cross": [("pitch", "yaw"), ("yaw", "pitch")],
}
MAP_TITLES = {
    "in_plane": "in-plane entries (pitch-pitch)",
    "out_of_plane": "out-of-plane entries (yaw-yaw)",
    "cross": "cross entries (pitch-yaw and yaw-pitch)",
}


def k_max_of(gaf: GAF) -> float:
    """The band limit in reduced frequency, k_max = omega_max L_ref / V."""
    return gaf.band_omega_max_rad_s * gaf.reference_length_m / gaf.speed_m_s


def pulse_spectrum(time_s: np.ndarray, q: np.ndarray, frequency_resolution_rad_s: float):
    """omega (rad/s) and |Q(omega)| / max |Q| of a sampled pulse, zero-padded as the GAF
    identification pads it (:func:`scripts.aero.identify_gaf.identify_gaf`)."""
    dt = float(time_s[1] - time_s[0])
    n_fft = max(
        q.size, int(2 ** math.ceil(math.log2(2 * math.pi / (frequency_resolution_rad_s * dt))))
    )
    qf = np.abs(np.fft.rfft(q, n_fft))
    omega = 2.0 * math.pi * np.fft.rfftfreq(n_fft, dt)
    return omega, qf / qf.max()


def band_integral(gaf: GAF) -> np.ndarray:
    """(n, n) integral of |E_nm(i k)| over the band 0 <= k <= k_max, in m^3.

    Trapezoidal rule on the GAF's k grid, closed at k_max by |E| linearly interpolated there
    when k_max falls between two samples: exact for |E| piecewise linear in k on the grid
    (E constant gives |E| k_max)."""
    k = gaf.k
    kmax = k_max_of(gaf)
    absE = np.abs(gaf.E)
    inside = k <= kmax * (1.0 + 1e-12)
    kk, aa = k[inside], absE[inside]
    if kk[-1] < kmax * (1.0 - 1e-12):
        j = int(np.searchsorted(k, kmax))
        if j >= k.size:
            raise ValueError(f"GAF: tabulated up to k = {k[-1]:.4g} only, below k_max {kmax:.4g}")
        w = (kmax - k[j - 1]) / (k[j] - k[j - 1])
        aa = np.concatenate([aa, ((1.0 - w) * absE[j - 1] + w * absE[j])[None]])
        kk = np.append(kk, kmax)
    return np.trapezoid(aa, kk, axis=0)


def band_maps(gaf: GAF, planes: dict[str, str]) -> dict[str, list[tuple]]:
    """The panels of the three maps: {map: [(row ids, column ids, integral block), ...]}, rows
    the projection modes n, columns the driving modes m (blocks with no mode are left out)."""
    ids = [str(i) for i in gaf.mode_ids]
    integral = band_integral(gaf)
    out = {}
    for name, blocks in MAP_BLOCKS.items():
        panels = []
        for row_plane, col_plane in blocks:
            rows = [i for i, m in enumerate(ids) if planes.get(m, "") == row_plane]
            cols = [i for i, m in enumerate(ids) if planes.get(m, "") == col_plane]
            if rows and cols:
                panels.append(
                    ([ids[i] for i in rows], [ids[i] for i in cols], integral[np.ix_(rows, cols)])
                )
        out[name] = panels
    return out


def gaf_axes(ax_re, ax_im, k: np.ndarray, kmax: float) -> None:
    """Re and Im of E_nm against k on two axes: the band limit k_max marked and what lies
    beyond it shaded, zero line, labels with units."""
    for ax, part in ((ax_re, "Re"), (ax_im, "Im")):
        ax.axvline(kmax, color="tab:red", lw=1.0)
        ax.axvspan(kmax, float(k[-1]), color="0.85", alpha=0.5, lw=0)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_ylabel(f"{part} $E_{{nm}}$ (m$^3$)")
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.set_xlim(0.0, float(k[-1]))
    ax_re.text(
        kmax,
        0.97,
        f"band limit $k_{{max}}$ = {kmax:.3g} ",
        transform=ax_re.get_xaxis_transform(),
        color="tab:red",
        fontsize=7.5,
        ha="right",
        va="top",
        bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0),
    )
    ax_im.set_xlabel(r"$k = \omega L_{ref} / V$ (-)")


def plot_pulse(
    path,
    runs: list[ModalForces],
    gaf: GAF,
    min_pulse_floor: float,
    frequency_resolution_rad_s: float,
    analytic=None,
    title: str = "",
) -> Figure:
    """Fig. 2: q(t) of the forced runs (top) and |Q|/max|Q| against k (bottom, log scale) with
    the band limit k_max, the pulse floor measured over the band and the required floor.

    Runs with the same pulse share one curve. ``analytic``: optional callable omega ->
    |Q(omega)|/|Q(0)| (the Gaussian pulse's closed form) drawn dashed."""
    L, V = gaf.reference_length_m, gaf.speed_m_s
    kmax = k_max_of(gaf)
    pulses: list[tuple[list[str], ModalForces]] = []
    for r in runs:
        for names, first in pulses:
            if first.q.shape == r.q.shape and np.array_equal(first.q, r.q):
                names.append(str(r.driving_mode))
                break
        else:
            pulses.append(([str(r.driving_mode)], r))
    fig = Figure(figsize=(6.4, 6.6))
    ax_t, ax_k = fig.subplots(2, 1)
    # suptitle (2 lines) and top axis above, x label and top axis between, x label below
    place_axes(fig, [ax_t, ax_k], left=0.78, right=0.3, bottom=0.5, top=0.82, hgap=0.92)
    colours = line_colours(len(pulses))
    for (names, r), c in zip(pulses, colours, strict=True):
        label = "every forced run" if len(pulses) == 1 else ", ".join(names)
        ax_t.plot(r.time_s, r.q, color=c, lw=1.2, label=label)
        omega, mag = pulse_spectrum(r.time_s, r.q, frequency_resolution_rad_s)
        ax_k.semilogy(omega * L / V, mag, color=c, lw=1.2, label=f"|Q| / max |Q|, {label}")
    ax_t.set_xlabel("t (s)")
    ax_t.set_ylabel("q (-)  (modal coordinate)")
    ax_t.set_xlim(0.0, float(max(r.time_s[-1] for _, r in pulses)))
    ax_t.grid(True, lw=0.4, alpha=0.5)
    ax_t.legend(fontsize=7.5, loc="upper right")
    top_axis(ax_t, V / L, r"$t\,V/L_{ref}$ (-)")
    k_hi = 3.0 * kmax
    if analytic is not None:
        kk = np.linspace(0.0, k_hi, 400)
        ax_k.semilogy(kk, analytic(kk * V / L), "k--", lw=0.9, label="closed form (Eq. 13)")
    ax_k.axvline(kmax, color="tab:red", lw=1.0, label=f"band limit $k_{{max}}$ = {kmax:.3g}")
    ax_k.axvspan(kmax, k_hi, color="0.85", alpha=0.5, lw=0)
    if gaf.pulse_floor is not None:
        floor = float(np.min(gaf.pulse_floor))
        ax_k.hlines(
            floor,
            0.0,
            kmax,
            color="tab:green",
            lw=1.2,
            ls="-.",
            label=f"pulse floor over the band {floor:.3g}",
        )
    ax_k.axhline(
        min_pulse_floor,
        color="tab:purple",
        lw=0.9,
        ls=":",
        label=f"required floor (gaf.min_pulse_floor) {min_pulse_floor:.3g}",
    )
    ax_k.set_xlim(0.0, k_hi)
    ax_k.set_ylim(min(0.1 * min_pulse_floor, 1e-4), 2.0)
    ax_k.set_xlabel(r"$k = \omega L_{ref} / V$ (-)")
    ax_k.set_ylabel("|Q(k)| / max |Q| (-)")
    ax_k.grid(True, which="both", lw=0.3, alpha=0.5)
    ax_k.legend(fontsize=7, loc="lower left", framealpha=0.95)
    top_axis(ax_k, V / L / (2 * math.pi), "f (Hz)")
    fig.suptitle(title or f"Prescribed pulse: {flight_text(gaf.flight)}", fontsize=9)
    return _save(fig, path)


def _response_end(run: ModalForces, fraction: float = 1e-3) -> float:
    """A time axis limit: 1.5 times the last time any force exceeds ``fraction`` of the peak
    (the whole record when the response lasts to its end or vanishes)."""
    mag = np.abs(run.force_m3).max(axis=1)
    t_end = float(run.time_s[-1])
    if mag.max() <= 0:
        return t_end
    last = float(run.time_s[np.nonzero(mag > fraction * mag.max())[0][-1]])
    return min(t_end, 1.5 * last)


def plot_forces(
    path,
    run: ModalForces,
    planes: dict[str, str],
    title: str = "",
    reference_length_m: float | None = None,
) -> Figure:
    """Fig. 9: e_n^(m)(t) / q_D of the driving mode m projected on every mode n; projections on
    a mode of the driving mode's plane solid, on a mode of another plane dashed."""
    fig = Figure(figsize=(6.4, 5.0))
    ax = fig.subplots()
    m = str(run.driving_mode)
    ids = [str(i) for i in run.mode_ids]
    for n, c in zip(ids, line_colours(len(ids)), strict=True):
        same = planes.get(n, "") == planes.get(m, "")
        ax.plot(
            run.time_s,
            run.force_m3[:, ids.index(n)],
            color=c,
            lw=1.5 if n == m else 1.0,
            ls="-" if same else "--",
            label=f"n = {n}",
        )
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$e_n^{(m)}(t) / q_D$ (m$^3$)")
    ax.set_xlim(0.0, _response_end(run))
    ax.grid(True, lw=0.4, alpha=0.5)
    L = reference_length_m or run.flight.get("reference_length_m")
    V = run.flight.get("speed_m_s")
    if L and V:
        top_axis(ax, V / L, r"$t\,V/L_{ref}$ (-)")
    plane = PLANE_NAMES.get(planes.get(m, ""), planes.get(m, "") or "no plane")
    ax.set_title(
        title
        or f"Generalized forces from the motion of m = {m}, {plane}\n{flight_text(run.flight)}",
        fontsize=8.5,
    )
    ax.text(
        0.99,
        0.02,
        f"record to t = {run.time_s[-1]:.3g} s; shown while max |e| > 1e-3 of its peak",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize=7,
        color="0.35",
    )
    below = legend_below(
        fig,
        fontsize=7,
        ncols=min(4, len(ids)),
        title="projection mode n (solid: plane of m, dashed: other plane)",
        title_fontsize=7,
    )
    # two title lines and the top axis above; tick labels and x label above the legend
    place_axes(fig, ax, left=1.0, right=0.25, bottom=below + 0.5, top=0.76)
    return _save(fig, path)


def plot_gaf_row(path, gaf: GAF, row: str, planes: dict[str, str], title: str = "") -> Figure:
    """Fig. 10: Re and Im of E_nm(i k) of the GAF row n = ``row`` against k for every column m,
    with the band limit; columns of the row's plane solid, of another plane dashed."""
    ids = [str(i) for i in gaf.mode_ids]
    n = ids.index(row)
    k = gaf.k
    kmax = k_max_of(gaf)
    fig = Figure(figsize=(6.4, 6.8))
    ax_re, ax_im = fig.subplots(2, 1, sharex=True)
    for j, (m, c) in enumerate(zip(ids, line_colours(len(ids)), strict=True)):
        ls = "-" if planes.get(m, "") == planes.get(row, "") else "--"
        lw = 1.5 if m == row else 1.0
        label = f"m = {m}"
        ax_re.plot(k, gaf.E[:, n, j].real, color=c, ls=ls, lw=lw, label=label)
        ax_im.plot(k, gaf.E[:, n, j].imag, color=c, ls=ls, lw=lw)
    gaf_axes(ax_re, ax_im, k, kmax)
    top_axis(ax_re, gaf.speed_m_s / gaf.reference_length_m / (2 * math.pi), "f (Hz)")
    plane = PLANE_NAMES.get(planes.get(row, ""), planes.get(row, "") or "no plane")
    ax_re.set_title(title or f"GAF row n = {row}, {plane}\n{flight_text(gaf.flight)}", fontsize=8.5)
    below = legend_below(
        fig,
        fontsize=7,
        ncols=min(4, len(ids)),
        title="driving mode m (solid: plane of n, dashed: other plane)",
        title_fontsize=7,
    )
    place_axes(fig, [ax_re, ax_im], left=1.0, right=0.25, bottom=below + 0.5, top=0.76, hgap=0.15)
    return _save(fig, path)


def plot_band_map(
    path, gaf: GAF, planes: dict[str, str], which: str, title: str = "", maps=None
) -> Figure:
    """Figs. 11-13: the band integral of |E_nm| over 0 <= k <= k_max of the entries ``which``
    ("in_plane", "out_of_plane" or "cross"), rows n (force) by columns m (motion), each cell
    with its value; the title gives the largest entry against the largest in-plane or
    out-of-plane one."""
    maps = maps if maps is not None else band_maps(gaf, planes)
    panels = maps[which]
    same_plane = [b for key in ("in_plane", "out_of_plane") for _, _, b in maps[key]]
    ref = max((float(b.max()) for b in same_plane), default=0.0)
    kmax = k_max_of(gaf)
    n_pan = max(1, len(panels))
    width = max(len(c) for _, c, _ in panels) if panels else 1
    height = max(len(r) for r, _, _ in panels) if panels else 1
    # the margins below, 0.9 in a mode and 1.9 in at least a panel (its title), at least 5.8
    # in wide in all (the suptitle's lines)
    panel_w = max(0.9 * width, 1.9)
    fig = Figure(
        figsize=(max(5.8, 2.5 + panel_w * n_pan + 0.95 * (n_pan - 1)), 1.9 + 0.75 * height),
    )
    axes = np.atleast_1d(fig.subplots(1, n_pan, squeeze=False)[0])
    # suptitle (2 lines), panel titles; mode names as tick labels; the colorbar at the right
    box = place_axes(
        fig,
        [list(axes)],
        left=0.95,
        right=1.55,
        bottom=0.8,
        top=0.62 if len(panels) > 1 else 0.45,
        wgap=0.95,
    )
    label = r"$\int_0^{k_{max}} |E_{nm}(ik)|\,dk$ (m$^3$)"
    if not panels:
        axes[0].text(0.5, 0.5, "no modes of these planes", ha="center", va="center")
        axes[0].set_axis_off()
    vmax = max((float(b.max()) for _, _, b in panels), default=1.0) or 1.0
    im = None
    for ax, (rows, cols, block) in zip(axes, panels, strict=False):
        if len(panels) > 1:
            ax.set_title(f"n: {planes[rows[0]]} modes, m: {planes[cols[0]]} modes", fontsize=8)
        im = ax.imshow(block, cmap="viridis", vmin=0.0, vmax=vmax, aspect="auto")
        for i in range(block.shape[0]):
            for j in range(block.shape[1]):
                v = block[i, j]
                ax.text(
                    j,
                    i,
                    f"{v:.3g}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if v < 0.6 * vmax else "black",
                )
        ax.set_xticks(range(len(cols)), cols, rotation=35, ha="right", fontsize=7)
        ax.set_yticks(range(len(rows)), rows, fontsize=7)
        ax.set_xlabel("driving mode m (motion)", fontsize=8)
        ax.set_ylabel("projection mode n (force)", fontsize=8)
    if im is not None:
        colorbar_beside(fig, im, box, pad=0.35, shrink=0.9, label=label)
    big = max((float(b.max()) for _, _, b in panels), default=0.0)
    rel = ""
    if which == "cross" and ref > 0:
        rel = f"largest entry {100.0 * big / ref:.2g} % of the largest same-plane one, "
    fig.suptitle(
        title
        or (
            f"Band integral of |E_nm| over 0 <= k <= {kmax:.3g}: {MAP_TITLES[which]}\n"
            f"{rel}{flight_text(gaf.flight)}"
        ),
        fontsize=8.5,
    )
    return _save(fig, path)


def main(snakemake) -> None:
    from pathlib import Path

    from scripts.aero.identify_gaf import forced_runs
    from scripts.cfd.motion import MotionLaw, gaussian_pulse_spectrum
    from scripts.common.logs import setup_logging
    from scripts.structure.modal_data import Modes

    setup_logging(snakemake)
    p = snakemake.params
    out = snakemake.output
    runs = forced_runs(snakemake.input.forces, p.gaf.get("simultaneous_tail", "none"))
    gaf = GAF.from_h5(snakemake.input.gaf)
    modes = Modes.from_h5(snakemake.input.modes)
    planes = {str(i): str(pl) for i, pl in zip(modes.mode_id, modes.plane, strict=True)}
    missing = [str(i) for i in gaf.mode_ids if str(i) not in planes]
    if missing:
        raise ValueError(f"aero figures: GAF modes {missing} are not in the modes artefact")
    no_plane = [str(i) for i in gaf.mode_ids if planes[str(i)] not in ("pitch", "yaw")]
    if no_plane:
        log.warning("modes %s have no bending plane: they are in none of the band maps", no_plane)
    motion = MotionLaw.from_params(p.motion)
    analytic = None
    if motion.law == "gaussian":
        q0 = abs(gaussian_pulse_spectrum(0.0, motion.amplitude, motion.window_s, motion.kappa))

        def analytic(w):
            return (
                np.abs(gaussian_pulse_spectrum(w, motion.amplitude, motion.window_s, motion.kappa))
                / q0
            )

    plot_pulse(
        out.pulse,
        runs,
        gaf,
        p.gaf["min_pulse_floor"],
        p.gaf["frequency_resolution_rad_s"],
        analytic,
        f"{p.point}: prescribed pulse (Eq. 13) and its spectrum\n{flight_text(gaf.flight)}",
    )
    by_mode = {str(r.driving_mode): r for r in runs}
    for path in out.forces:
        m = Path(path).stem.removeprefix("forces_")
        plot_forces(path, by_mode[m], planes, reference_length_m=gaf.reference_length_m)
    for path in out.gaf_rows:
        plot_gaf_row(path, gaf, Path(path).stem.removeprefix("gaf_row_"), planes)
    maps = band_maps(gaf, planes)
    for which in MAP_BLOCKS:
        plot_band_map(getattr(out, f"map_{which}"), gaf, planes, which, maps=maps)
        for rows, cols, block in maps[which]:
            log.info(
                "%s: band integral of |E| (m^3), rows %s, columns %s:\n%s",
                which,
                rows,
                cols,
                np.array2string(block, precision=4),
            )


if "snakemake" in globals():
    main(snakemake)  # noqa: F821

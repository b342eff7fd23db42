"""Time laws q_m(t) of the prescribed modal motion (Eq. 13 or any user law).

The Gaussian pulse of the paper, q(t) = C exp(-((t - T/2) / (kappa T))^2), has the spectrum

    Q(omega) = C kappa T sqrt(pi) exp(-(omega kappa T)^2 / 4) exp(-i omega T / 2),

so the ratio r = |Q(omega_max)| / |Q(0)| fixes kappa = 2 sqrt(ln(1/r)) / (omega_max T).
Defaults (C = 0.325, T = 0.05 s as in the paper, kappa = 0.1): |Q| stays above 0.907 |Q(0)| up to
the band edge omega = 125 rad/s (k = 1.1 at the reference point) and q(0) / C = exp(-25) = 1.4e-11,
so the surface starts from rest; the time step must resolve the pulse, dt <= kappa T / 20.
A user law is ``module:function`` called as ``function(t, **parameters) -> q`` (array of t).

The stored record (``motion.store_every``): the CFD steps at dt, but the band needs far fewer
samples (the default's Nyquist frequency pi / dt = 12,566 rad/s against a band of 125). Storing
one step in n samples the same history at n dt; what that folds into the band is the part of
the response above the stored Nyquist frequency pi / (n dt), the input's spectrum there times
the transfer function. ``auto`` keeps the largest power of two n (the identification's FFT
grid stays the same) at which the input's spectrum above pi / (n dt) is at most
``MAX_ALIASED_INPUT`` of its peak, for an adapter whose every step is exact to round-off
(``CFDAdapter.exact_history``); an iterative code keeps every step, since the inner residual
left in each step is broad-band and one step in n would fold n times its in-band power into the
band. Default: n = 4 (|Q| above 3,142 rad/s is 3e-13 of its peak, round-off; at n = 8 it is
2e-7 above 1,571 rad/s), and the identified GAF of the default campaign moves by 8e-12 of its
largest entry (n = 8: 6e-11, n = 16: 2.8e-4).
"""

from __future__ import annotations

import importlib
import inspect
import math
from dataclasses import dataclass

import numpy as np

from scripts.common.code_hash import file_hash

#: largest q(0)/C of a Gaussian pulse: the motion must start from rest, not by a jump
MAX_START_RATIO = 1e-3
_KAPPA_AT_REST = 0.5 / math.sqrt(-math.log(MAX_START_RATIO))
#: largest |Q(omega)| / max |Q| of the input above the stored record's Nyquist frequency
#: (``motion.store_every``): 1e-7 of the smallest admissible pulse floor in the band (1e-3)
MAX_ALIASED_INPUT = 1e-10
#: the strides ``motion.store_every: auto`` tries, largest first: powers of two, so that the
#: zero-padded FFT of the identification keeps its frequency grid
AUTO_STRIDES = (64, 32, 16, 8, 4, 2)


def input_spectrum(q: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(omega, |Q(omega)|) of the samples ``q`` (n_steps,) or (n_steps, n_inputs) at step dt,
    8 times zero padded (numerically, any law)."""
    q = np.asarray(q, dtype=float)
    n = 1 << int(math.ceil(math.log2(8 * q.shape[0])))
    return 2.0 * math.pi * np.fft.rfftfreq(n, dt_s), np.abs(np.fft.rfft(q, n, axis=0))


def aliased_input(q: np.ndarray, dt_s: float, stride: int) -> float:
    """max |Q(omega)| / max |Q| over omega >= pi / (stride dt) of the samples ``q``: the input's
    spectrum that keeping one sample in ``stride`` folds into the stored band."""
    w, qf = input_spectrum(q, dt_s)
    peak = qf.max()
    return float(qf[w >= math.pi / (stride * dt_s)].max() / peak) if peak > 0 else 0.0


def parse_store_every(value) -> int | None:
    """``motion.store_every``: "auto" (None) or a whole number of steps >= 1."""
    if value is None or value == "auto":
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(
            f"motion.store_every = {value!r}: give auto or a whole number of time steps >= 1"
        )
    return int(value)


def gaussian_pulse(t: np.ndarray, amplitude: float, window_s: float, kappa: float) -> np.ndarray:
    """Eq. 13 of the paper: q(t) = C exp(-((t - T/2) / (kappa T))^2)."""
    return amplitude * np.exp(-(((np.asarray(t) - 0.5 * window_s) / (kappa * window_s)) ** 2))


def gaussian_pulse_spectrum(omega, amplitude: float, window_s: float, kappa: float):
    """Continuous Fourier transform of the pulse, int q(t) exp(-i omega t) dt."""
    w = np.asarray(omega, dtype=float)
    kt = kappa * window_s
    return (
        amplitude
        * kt
        * math.sqrt(math.pi)
        * np.exp(-((w * kt) ** 2) / 4.0)
        * np.exp(-0.5j * w * window_s)
    )


def kappa_for_ratio(ratio: float, omega_max_rad_s: float, window_s: float) -> float:
    """kappa such that |Q(omega_max)| / |Q(0)| = ratio."""
    if not 0.0 < ratio < 1.0:
        raise ValueError(f"pulse ratio = {ratio!r}: must lie in (0, 1)")
    return 2.0 * math.sqrt(math.log(1.0 / ratio)) / (omega_max_rad_s * window_s)


@dataclass(frozen=True)
class MotionLaw:
    """Time law of the prescribed motion and its time grid (from ``motion`` in the config)."""

    law: str  # "gaussian" or "module:function"
    amplitude: float
    window_s: float
    kappa: float
    time_step_s: float
    record_s: float
    parameters: dict | None = None
    store_every: int | None = None  # steps between two stored samples; None: auto

    @classmethod
    def from_params(cls, p: dict) -> MotionLaw:
        law = MotionLaw(
            law=p.get("law", "gaussian"),
            amplitude=float(p["amplitude"]),
            window_s=float(p["window_s"]),
            kappa=float(p["kappa"]),
            time_step_s=float(p["time_step_s"]),
            record_s=float(p["record_s"]),
            parameters=dict(p.get("parameters") or {}),
            store_every=parse_store_every(p.get("store_every", "auto")),
        )
        law.validate()
        return law

    def validate(self) -> None:
        for name in ("amplitude", "window_s", "time_step_s", "record_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"motion.{name} = {v!r}: must be > 0")
        if self.law == "gaussian":
            if not 0.0 < self.kappa < 1.0:
                raise ValueError(f"motion.kappa = {self.kappa!r}: must lie in (0, 1) (Eq. 13)")
            q0 = math.exp(-((0.5 / self.kappa) ** 2))
            if q0 > MAX_START_RATIO:
                raise ValueError(
                    f"motion.kappa = {self.kappa!r}: the pulse starts at q(0)/C = {q0:.2g}, not "
                    f"from rest (an impulsive start); use kappa <= {_KAPPA_AT_REST:.3f}"
                )
            if self.time_step_s > self.kappa * self.window_s / 20.0:
                raise ValueError(
                    f"motion.time_step_s = {self.time_step_s!r}: does not resolve the pulse; "
                    f"use dt <= kappa T / 20 = {self.kappa * self.window_s / 20.0:.3g} s"
                )
            if self.record_s < self.window_s:
                raise ValueError(
                    f"motion.record_s = {self.record_s!r}: shorter than the pulse window "
                    f"T = {self.window_s}; record at least T plus the decay of the response"
                )
        elif ":" not in self.law:
            raise ValueError(f"motion.law = {self.law!r}: use 'gaussian' or 'module:function'")
        else:
            self.q(self.time_grid())  # imports the user's law and checks what it returns

    def _user_law(self):
        module, _, func = self.law.partition(":")
        try:
            return getattr(importlib.import_module(module), func)
        except (ImportError, AttributeError) as exc:
            raise ValueError(
                f"motion.law = {self.law!r}: cannot import it ({type(exc).__name__}: {exc}); "
                "give module:function of an importable module"
            ) from None

    def law_source_hash(self) -> str:
        """sha256 of the source file of a user law's module ("" for the Gaussian pulse): the
        forced runs depend on that file's content, not only on the law's name."""
        if self.law == "gaussian":
            return ""
        module = importlib.import_module(self.law.partition(":")[0])
        path = inspect.getsourcefile(module) if hasattr(module, "__file__") else None
        if not path:
            return f"{module.__name__} (no source file)"
        return file_hash(path)

    def time_grid(self) -> np.ndarray:
        n = int(round(self.record_s / self.time_step_s)) + 1
        return self.time_step_s * np.arange(n)

    def q(self, t: np.ndarray) -> np.ndarray:
        if self.law == "gaussian":
            return gaussian_pulse(t, self.amplitude, self.window_s, self.kappa)
        f = self._user_law()
        try:
            q = np.asarray(f(np.asarray(t), **(self.parameters or {})), dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"motion.law = {self.law!r}: calling it with the time samples and "
                f"motion.parameters failed ({type(exc).__name__}: {exc}); fix the law or its "
                "parameters"
            ) from None
        if q.shape != np.shape(t) or not np.all(np.isfinite(q)):
            raise ValueError(
                f"motion.law = {self.law!r}: returned shape {q.shape} or non-finite values; it "
                "must return one finite q per time sample"
            )
        return self.amplitude * q

    def store_stride(self, exact_history: bool, steps: int, q: np.ndarray | None = None) -> int:
        """Steps between two stored samples of a forced run of ``steps`` time steps driven by
        the samples ``q`` (default: this law's record); ``steps`` (a per-mode record's, or the
        window of one input of a run of several) must be a multiple of it. ``auto``: the largest
        of :data:`AUTO_STRIDES` that divides ``steps`` and folds at most
        :data:`MAX_ALIASED_INPUT` of the input's spectrum into the band, where the adapter's
        every step is exact (``exact_history``), else 1. A number: that stride, refused with a
        one-line error where it does not divide the steps or would alias the input."""
        if self.store_every is None and not exact_history:
            return 1
        q = self.q(self.time_grid()) if q is None else q
        if self.store_every is None:
            for n in AUTO_STRIDES:
                if steps % n == 0 and aliased_input(q, self.time_step_s, n) <= MAX_ALIASED_INPUT:
                    return n
            return 1
        n = self.store_every
        if n > 1 and steps % n:
            raise ValueError(
                f"motion.store_every = {n}: does not divide the record's {steps} time steps; "
                "give a divisor of them, or auto"
            )
        if n > 1 and (a := aliased_input(q, self.time_step_s, n)) > MAX_ALIASED_INPUT:
            raise ValueError(
                f"motion.store_every = {n}: the input's spectrum above the stored Nyquist "
                f"frequency {math.pi / (n * self.time_step_s):.0f} rad/s is {a:.1e} of its peak "
                f"(> {MAX_ALIASED_INPUT:g}), so the stored record would alias into the band; "
                "give a smaller stride, or auto"
            )
        return n

    def band_floor(self, omega_max_rad_s: float) -> float:
        """min |Q(omega)| / max |Q| over 0 <= omega <= omega_max (numerically, any law)."""
        w, qf = input_spectrum(self.q(self.time_grid()), self.time_step_s)
        band = w <= omega_max_rad_s
        return float(qf[band].min() / qf.max())


#: how the forced runs move the modes (``motion.excitation``): one run per mode (the paper's),
#: or all modes in one run by time-shifted pulses (README, Excitation)
EXCITATIONS = ("per_mode", "simultaneous", "mirror_pairs")
#: the configuration keys of the excitation, apart from the time law's own
EXCITATION_KEYS = ("excitation", "pulse_spacing_s")
#: largest |q_l| of another input inside an input's window, relative to that input's peak: the
#: start-from-rest tolerance of a per-mode run (a Gaussian pulse of window T in a window of at
#: least T is at most q(0)/C there: 1.4e-11 with the defaults)
MAX_INPUT_OVERLAP = MAX_START_RATIO


def law_params(motion: dict) -> dict:
    """The time law's keys of ``motion`` (without the excitation's): what a forced run of one
    mode depends on, so that the excitation settings never rerun the per-mode runs."""
    return {k: v for k, v in motion.items() if k not in EXCITATION_KEYS}


@dataclass(frozen=True)
class Excitation:
    """All inputs in one run: input m is the law's pulse shifted by m * spacing.

    Input m moves on its window of steps [m n, (m + 1) n] (n = spacing / dt) and rests outside
    it; its samples there are exactly those of a per-mode run with ``record_s = spacing``. The
    run has n_inputs * n + 1 steps. The inputs are then separated by cutting the record into
    those windows (``scripts.aero.identify_gaf.separate_inputs``): exact as long as the other inputs
    rest inside a window (checked to ``MAX_INPUT_OVERLAP``) and the response to an input has
    decayed by the end of its window (the GAF's ``max_decay`` check, per window).
    """

    kind: str
    spacing_s: float

    @classmethod
    def from_params(cls, motion: dict) -> Excitation:
        kind = motion.get("excitation", "per_mode")
        if kind not in EXCITATIONS:
            raise ValueError(f"motion.excitation = {kind!r}: use one of {', '.join(EXCITATIONS)}")
        law = MotionLaw.from_params(law_params(motion))
        spacing = motion.get("pulse_spacing_s")
        spacing = law.record_s if spacing is None else float(spacing)
        exc = cls(kind, spacing)
        if kind == "simultaneous":
            exc.validate(law)
        return exc

    def validate(self, law: MotionLaw) -> None:
        s = self.spacing_s
        if not (math.isfinite(s) and s > 0):
            raise ValueError(f"motion.pulse_spacing_s = {s!r}: must be > 0")
        n = round(s / law.time_step_s)
        if n < 4 or abs(n * law.time_step_s - s) > 1e-9 * s:
            raise ValueError(
                f"motion.pulse_spacing_s = {s!r}: not a whole number (>= 4) of time steps "
                f"{law.time_step_s!r} s; give a multiple of motion.time_step_s"
            )
        if law.law == "gaussian" and s < law.window_s:
            raise ValueError(
                f"motion.pulse_spacing_s = {s!r}: shorter than the pulse window "
                f"T = {law.window_s}; give at least T plus the decay of the response"
            )
        q = law.q(self.window_time(law))
        peak = np.abs(q).max()
        ends = max(abs(q[0]), abs(q[-1])) / peak if peak > 0 else 1.0
        if ends > MAX_INPUT_OVERLAP:
            raise ValueError(
                f"motion.pulse_spacing_s = {s!r}: the pulse is at {ends:.1e} of its peak at the "
                f"ends of its window (> {MAX_INPUT_OVERLAP:g}), so the inputs overlap; lengthen "
                "the spacing or narrow the pulse (motion.kappa)"
            )

    def window_steps(self, law: MotionLaw) -> int:
        """Steps between two inputs' pulses (each input's window has this + 1 samples)."""
        return int(round(self.spacing_s / law.time_step_s))

    def window_time(self, law: MotionLaw) -> np.ndarray:
        return law.time_step_s * np.arange(self.window_steps(law) + 1)

    def time_grid(self, law: MotionLaw, n_inputs: int) -> np.ndarray:
        return law.time_step_s * np.arange(n_inputs * self.window_steps(law) + 1)

    def q(self, law: MotionLaw, n_inputs: int) -> np.ndarray:
        """(n_steps, n_inputs): input m is the law's samples on its window, zero elsewhere."""
        n = self.window_steps(law)
        window = law.q(self.window_time(law))
        out = np.zeros((n_inputs * n + 1, n_inputs))
        for m in range(n_inputs):  # one slice per input (a handful), no loop over steps
            out[m * n : (m + 1) * n + 1, m] = window
        return out

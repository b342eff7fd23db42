"""Time laws q_m(t) of the prescribed modal motion (Eq. 13 or any user law).

The Gaussian pulse of the paper, q(t) = C exp(-((t - T/2) / (kappa T))^2), has the spectrum

    Q(omega) = C kappa T sqrt(pi) exp(-(omega kappa T)^2 / 4) exp(-i omega T / 2),

so the ratio r = |Q(omega_max)| / |Q(0)| fixes kappa = 2 sqrt(ln(1/r)) / (omega_max T).
Defaults (C = 0.325, T = 0.05 s as in the paper, kappa = 0.1): |Q| stays above 0.907 |Q(0)| up to
the band edge omega = 125 rad/s (k = 1.1 at the reference point) and q(0) / C = exp(-25) = 1.4e-11,
so the surface starts from rest; the time step must resolve the pulse, dt <= kappa T / 20.
A user law is ``module:function`` called as ``function(t, **parameters) -> q`` (array of t).
"""

from __future__ import annotations

import importlib
import inspect
import math
from dataclasses import dataclass

import numpy as np

from scripts.code_hash import file_hash

#: largest q(0)/C of a Gaussian pulse: the motion must start from rest, not by a jump
MAX_START_RATIO = 1e-3
_KAPPA_AT_REST = 0.5 / math.sqrt(-math.log(MAX_START_RATIO))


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

    def band_floor(self, omega_max_rad_s: float) -> float:
        """min |Q(omega)| / max |Q| over 0 <= omega <= omega_max (numerically, any law)."""
        t = self.time_grid()
        q = self.q(t)
        n = 1 << int(math.ceil(math.log2(8 * t.size)))
        qf = np.abs(np.fft.rfft(q, n))
        w = 2.0 * math.pi * np.fft.rfftfreq(n, self.time_step_s)
        band = w <= omega_max_rad_s
        return float(qf[band].min() / qf.max())

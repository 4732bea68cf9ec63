"""Building blocks of the adaptive fuzzy DSC design of Section 4 (pure numpy).

- :class:`GaussianFLS`: the fuzzy basis vector of eq (4)-(7);
- :class:`DscFilter`: the first-order dynamic-surface filter of eq (19)/(33);
- :class:`AdaptiveFuzzyLoop`: step 2 of one channel, the control law of eq (27)/(41)
  with the adaptive laws of eq (28)/(42).

The controller runs at the sample period dt; every continuous law is advanced
by its exact solution over dt with the forcing held (exponential integrator),
so the very stiff leakage of eq (58) (k_Gamma^zeta / k_Gamma_zeta = 1e4 1/s)
stays stable at dt = 0.1 s, where explicit Euler would diverge.

Everything here works on floats (the basis has a handful of rules, where numpy's
per-call overhead would dominate); the decay factors exp(-dt/...) are computed once
per sample period, not every sample.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


class GaussianFLS:
    """Normalised Gaussian fuzzy basis of eq (5)/(7) for a scalar input.

    phi_l(x) = exp(-(x - mu_l)^2 / (2 sigma^2)) / sum_j exp(-(x - mu_j)^2 / (2 sigma^2))
    """

    def __init__(self, centres, width: float):
        self.centres = np.asarray(centres, dtype=float)
        if self.centres.size < 2:
            raise ValueError("an FLS needs at least two rules (m > 1, Lemma 1)")
        if not width > 0:
            raise ValueError("FLS width must be > 0")
        self.inv_two_sigma2 = 1.0 / (2.0 * width * width)
        self._centres = tuple(self.centres.tolist())

    def basis(self, x: float) -> np.ndarray:
        d = x - self.centres
        w = np.exp(-d * d * self.inv_two_sigma2)
        total = w.sum()
        if total <= 1e-300:  # far outside every receptive field: nearest rule fires
            w = np.zeros_like(w)
            w[int(np.argmin(np.abs(d)))] = 1.0
            return w
        return w / total  # eq (5)

    def norm(self, x: float) -> float:
        """||phi(x)||_2, the FLS part of the damping terms gamma of eq (23)-(24), (37)-(38).

        The same basis as :meth:`basis`, on floats: ||w|| / sum(w) with w the
        unnormalised memberships (hypot scales, so tiny memberships do not underflow).
        """
        k = self.inv_two_sigma2
        w = [math.exp(-(x - c) * (x - c) * k) for c in self._centres]
        total = sum(w)
        if total <= 1e-300:  # far outside every receptive field: the nearest rule alone, ||e_l|| = 1
            return 1.0
        return math.hypot(*w) / total  # eq (5)


class DscFilter:
    """beta = alpha / (1 + eps s), beta(0) = alpha(0): eq (19) and (33)."""

    def __init__(self, eps: float):
        if not eps > 0:
            raise ValueError("DSC time constant eps must be > 0")
        self.eps = float(eps)
        self.beta = None
        self._dt, self._decay = None, 0.0  # exp(-dt/eps) of the last dt

    def reset(self) -> None:
        self.beta = None

    def derivative(self, alpha: float) -> float:
        """beta_dot = (alpha - beta)/eps = -q/eps, eq (20)/(34); initialises beta(0) = alpha(0)."""
        if self.beta is None:
            self.beta = alpha
        return (alpha - self.beta) / self.eps

    def advance(self, alpha: float, dt: float) -> None:
        """Exact filter update over dt with alpha held."""
        if dt != self._dt:
            self._dt, self._decay = dt, math.exp(-dt / self.eps)
        self.beta = alpha + (self.beta - alpha) * self._decay


def leaky_decay(k_rate: float, k_leak: float, dt: float) -> float | None:
    """exp(-k_leak dt / k_rate), the decay of :func:`leaky_update` over dt; None where the
    leakage is negligible (k_leak dt / k_rate < 1e-12) and the update is an Euler step."""
    a = k_leak / k_rate
    if a * dt < 1e-12:
        return None
    return math.exp(-a * dt)


_COMPUTE = object()  # leaky_update: no decay given


def leaky_update(x: float, x0: float, forcing: float, k_rate: float, k_leak: float, dt: float,
                 decay=_COMPUTE) -> float:
    """Exact solution over dt of  x_dot = (forcing - k_leak (x - x0)) / k_rate  with forcing held.

    ``decay``: :func:`leaky_decay` of (k_rate, k_leak, dt) when the caller has it (it depends
    on dt only); by default it is computed here.
    """
    e = leaky_decay(k_rate, k_leak, dt) if decay is _COMPUTE else decay
    if e is None:
        return x + dt * forcing / k_rate
    x_eq = x0 + forcing / k_leak
    return x_eq + (x - x_eq) * e


@dataclass(frozen=True)
class LoopGains:
    """Gains of one channel's step 2 (names as in eq (27)-(28) and (58)).

    k : k_u, k_r, k_x, ... of eq (27)/(41)
    k_lambda_rate, k_lambda_leak : k_lambda_zeta and k_lambda^zeta of eq (28)
    k_gamma_rate, k_gamma_leak : k_Gamma_zeta and k_Gamma^zeta of eq (28)
    lambda0, gamma0 : hat-lambda(0), hat-Gamma(0) (not given by the paper)
    a : design constant of kappa = gamma^2 / (2 a^2) (our reading of kappa)
    gamma_min, gamma_max : projection bounds keeping hat-Gamma positive and finite
    lambda_max : projection bound on hat-lambda (keeps the sampled loop inside its
        stability region when large transients drive lambda up)
    """

    k: float
    k_lambda_rate: float
    k_lambda_leak: float
    k_gamma_rate: float
    k_gamma_leak: float
    lambda0: float
    gamma0: float
    a: float
    gamma_min: float
    gamma_max: float
    lambda_max: float

    @staticmethod
    def from_config(c: dict, ch: str) -> "LoopGains":
        """Gains of channel ``ch`` from a controller's parameters (k_<ch>, gamma0_<ch>, ...,
        and the shared adaptive-law gains)."""
        return LoopGains(
            k=float(c[f"k_{ch}"]), k_lambda_rate=float(c["k_lambda_rate"]),
            k_lambda_leak=float(c["k_lambda_leak"]), k_gamma_rate=float(c["k_gamma_rate"]),
            k_gamma_leak=float(c["k_gamma_leak"]), lambda0=float(c[f"lambda0_{ch}"]),
            gamma0=float(c[f"gamma0_{ch}"]), a=float(c[f"a_{ch}"]),
            gamma_min=float(c[f"gamma_min_{ch}"]), gamma_max=float(c[f"gamma_max_{ch}"]),
            lambda_max=float(c[f"lambda_max_{ch}"]))


class AdaptiveFuzzyLoop:
    """Step 2 of one channel: chi of eq (27)/(41), input Gamma chi of eq (26)/(40), laws (28)/(42).

    ``compute`` returns the channel input Gamma_hat * chi; ``adapt`` advances
    lambda_hat and Gamma_hat over dt.
    """

    def __init__(self, g: LoopGains):
        self.g = g
        self._for = None  # (gains, dt) the constants below were computed for
        self.reset()

    def _constants(self, dt: float) -> None:
        g = self.g
        self._decay_lambda = leaky_decay(g.k_lambda_rate, g.k_lambda_leak, dt)
        self._decay_gamma = leaky_decay(g.k_gamma_rate, g.k_gamma_leak, dt)
        self._for = (g, dt)

    def reset(self) -> None:
        self.lambda_hat = self.g.lambda0
        self.gamma_hat = self.g.gamma0
        self._kappa = 0.0
        self._chi = 0.0
        self._e = 0.0

    def compute(self, e: float, beta_dot: float, damping: float, extra: float = 0.0) -> float:
        """Input for error e (u_ze or r_se), filtered-reference derivative beta_dot,
        damping term gamma (eq 23-24/37-38) and the extra coupling term of the
        UAV channels (-x_ae etc. in eq 27/41)."""
        g = self.g
        kappa = damping * damping / (2.0 * g.a * g.a)  # kappa = gamma^2 / (2 a^2)
        chi = -g.k * e + beta_dot - self.lambda_hat * kappa * e + extra  # eq (27)/(41)
        self._kappa, self._chi, self._e = kappa, chi, e
        return self.gamma_hat * chi  # eq (26)/(40): input = Gamma chi

    def adapt(self, dt: float) -> None:
        g, e = self.g, self._e
        f = self._for
        if f is None or f[0] is not g or f[1] != dt:
            self._constants(dt)
        # eq (28)/(42), lambda: mu_lambda e read as kappa e^2 (matches the proof, eq 45)
        lh = leaky_update(self.lambda_hat, g.lambda0, self._kappa * e * e, g.k_lambda_rate, g.k_lambda_leak, dt,
                          self._decay_lambda)
        self.lambda_hat = min(max(lh, 0.0), g.lambda_max)
        # eq (28)/(42), Gamma: forcing -chi e (sign that makes V_dot of eq 44 negative)
        gh = leaky_update(self.gamma_hat, g.gamma0, -self._chi * e, g.k_gamma_rate, g.k_gamma_leak, dt,
                          self._decay_gamma)
        self.gamma_hat = min(max(gh, g.gamma_min), g.gamma_max)

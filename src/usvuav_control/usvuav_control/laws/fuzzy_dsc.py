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

from usvuav_msgs_py.spec import INF, NONNEG, POS, S, Spec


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
        """||phi(x)||_2, the FLS part of the damping terms gamma of eq (23)-(24), (37)-(38)."""
        return self.basis_and_norm(x)[1]

    def basis_and_norm(self, x: float) -> tuple[tuple, float]:
        """(phi(x) as floats, ||phi(x)||): the basis of :meth:`basis` on floats (the rules are a
        handful: numpy's per-call overhead would dominate) and its norm, ||w|| / sum(w) with w the
        unnormalised memberships (hypot scales, so tiny memberships do not underflow)."""
        k = self.inv_two_sigma2
        w = [math.exp(-(x - c) * (x - c) * k) for c in self._centres]
        total = sum(w)
        if total <= 1e-300:
            i = min(range(len(w)), key=lambda j: abs(x - self._centres[j]))
            return tuple(1.0 if j == i else 0.0 for j in range(len(w))), 1.0
        return tuple(v / total for v in w), math.hypot(*w) / total  # eq (5)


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


def leaky_update(x: float, x0: float, forcing: float, k_rate: float, k_leak: float, dt: float, decay=_COMPUTE) -> float:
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
    prior : the nominal inertia the controller assumes for this channel (m_u [kg], m_r
        [kg m^2], I/d, ...): prior knowledge, not the plant's true value
    inner_rate : a, the bandwidth wanted of this inner loop [1/s]
    gamma0 : hat-Gamma(0) = prior * inner_rate / k, so that Gamma_hat(0) k / prior = a
        (the rule of docs/equations.md, "Gamma_hat(0)"); derived, not configured
    k_lambda_rate, k_lambda_leak : k_lambda_zeta and k_lambda^zeta of eq (28)
    k_gamma_rate, k_gamma_leak : k_Gamma_zeta and k_Gamma^zeta of eq (28)
    lambda0 : hat-lambda(0)
    a : design constant of kappa = gamma^2 / (2 a^2) (our reading of kappa)
    gamma_min, gamma_max : projection bounds of hat-Gamma (configured as multiples of gamma0)
    lambda_max : projection bound on hat-lambda
    w_rate, w_leak, w_max : gain, sigma-leakage [1/s] and projection bound |W_l| <= w_max of the
        FLS weights of eq (22) (our reading, docs/equations.md "FLS weights"); w_rate = 0: no FLS term
    adaptive : False holds every estimate: hat-lambda at 0, hat-Gamma at gamma0, W at 0 (the
        ablation of ``adaptation: off``)
    """

    k: float
    prior: float
    inner_rate: float
    k_lambda_rate: float
    k_lambda_leak: float
    k_gamma_rate: float
    k_gamma_leak: float
    lambda0: float
    a: float
    gamma_min: float
    gamma_max: float
    lambda_max: float
    w_rate: float = 0.0
    w_leak: float = 0.0
    w_max: float = math.inf
    adaptive: bool = True

    @property
    def gamma0(self) -> float:
        """hat-Gamma(0) = prior * inner_rate / k: the inner loop's rate is inner_rate at the prior inertia."""
        return self.prior * self.inner_rate / self.k

    @staticmethod
    def from_config(c: dict, ch: str) -> LoopGains:
        """Gains of channel ``ch`` from a controller's parameters (k_<ch>, prior_<ch>, ...,
        and the shared adaptive-law gains and ``adaptation`` switch)."""
        g0 = float(c[f"prior_{ch}"]) * float(c[f"inner_rate_{ch}"]) / float(c[f"k_{ch}"])
        lo, hi = (float(v) for v in c[f"gamma_range_{ch}"])
        return LoopGains(
            k=float(c[f"k_{ch}"]),
            prior=float(c[f"prior_{ch}"]),
            inner_rate=float(c[f"inner_rate_{ch}"]),
            k_lambda_rate=float(c["k_lambda_rate"]),
            k_lambda_leak=float(c["k_lambda_leak"]),
            k_gamma_rate=float(c["k_gamma_rate"]),
            k_gamma_leak=float(c["k_gamma_leak"]),
            lambda0=float(c[f"lambda0_{ch}"]),
            a=float(c[f"a_{ch}"]),
            gamma_min=lo * g0,
            gamma_max=hi * g0,
            lambda_max=float(c[f"lambda_max_{ch}"]),
            w_rate=float(c[f"w_rate_{ch}"]),
            w_leak=float(c[f"w_leak_{ch}"]),
            w_max=float(c[f"w_max_{ch}"]),
            adaptive=c["adaptation"] == "on",
        )


ESTIMATES = ("lambda", "gamma", "fls")  # the adaptive estimates of one channel, as reported

# ------------------------------------------------------------------ the parameters of a fuzzy DSC law

ADAPTATION = S(
    "on: the adaptive laws run; off: hat-lambda held at 0, hat-Gamma at hat-Gamma(0), "
    "the FLS weights at 0 (the ablation)",
    ("on", "off"),
)


def adaptive_law_params(eq: str) -> dict:
    """The gains of the adaptive laws of eq ``eq`` (28 or 28/42), shared by every channel, and the
    ablation switch."""
    return {
        "adaptation": ADAPTATION,
        "k_lambda_rate": POS(f"k_lambda_zeta of eq ({eq})"),
        "k_lambda_leak": NONNEG(f"k_lambda^zeta of eq ({eq})"),
        "k_gamma_rate": POS(f"k_Gamma_zeta of eq ({eq})"),
        "k_gamma_leak": NONNEG(f"k_Gamma^zeta of eq ({eq})"),
    }


def loop_gain_params(ch: str) -> dict:
    """The parameters of channel ``ch``'s step 2 (:meth:`LoopGains.from_config` reads them)."""
    return {
        f"k_{ch}": POS(f"gain k_{ch} of eq (27)/(41)"),
        f"prior_{ch}": POS(
            f"nominal inertia the controller assumes in channel {ch} (prior knowledge; "
            f"hat-Gamma_{ch}(0) = prior_{ch} inner_rate_{ch} / k_{ch}) [kg, kg m^2, ...]"
        ),
        f"inner_rate_{ch}": POS(f"bandwidth a_{ch} wanted of the {ch} inner loop at the prior inertia [1/s]"),
        f"gamma_range_{ch}": Spec(
            "float_array",
            f"projection bounds of hat-Gamma_{ch} as [low, high] multiples of hat-Gamma_{ch}(0)",
            0.0,
            INF,
            open_lo=True,
            min_len=2,
        ),
        f"lambda0_{ch}": NONNEG(f"initial hat-lambda_{ch}(0) of eq (28)/(42)"),
        f"lambda_max_{ch}": NONNEG(f"projection upper bound of hat-lambda_{ch}"),
        f"a_{ch}": POS(f"design constant a_{ch} of kappa = gamma^2/(2 a^2)"),
        f"w_rate_{ch}": NONNEG(f"adaptation gain of the FLS weights W_{ch} of eq (22) (0: no FLS term)"),
        f"w_leak_{ch}": NONNEG(f"sigma-leakage of the FLS weights W_{ch} [1/s]"),
        f"w_max_{ch}": POS(f"projection bound |W_{ch},l| <= w_max_{ch} of the FLS weights (chi units)"),
    }


def check_loop_params(p: dict, channels) -> None:
    """The rules between one channel's gains: hat-Gamma(0) inside its projection, hat-lambda(0) below
    its bound. Raises ValueError naming the parameter (the caller adds the node)."""
    for ch in channels:
        lo_hi = p[f"gamma_range_{ch}"]
        if len(lo_hi) != 2 or not lo_hi[0] <= 1.0 <= lo_hi[1]:
            raise ValueError(
                f"gamma_range_{ch} = {lo_hi} must be two multiples [low, high] with low <= 1 <= high "
                f"(hat-Gamma(0) inside its projection)"
            )
        if p[f"lambda0_{ch}"] > p[f"lambda_max_{ch}"]:
            raise ValueError(f"lambda0_{ch} must not exceed lambda_max_{ch}")


def clip_counted(x: float, lo: float, hi: float, counts: dict, key: str) -> tuple[float, bool]:
    """(x clipped to [lo, hi], whether it was): an actuator limit, counted in ``counts[key]``."""
    if lo <= x <= hi:
        return x, False
    counts[key] += 1
    return min(max(x, lo), hi), True


class AdaptiveFuzzyLoop:
    """Step 2 of one channel: chi of eq (27)/(41), input Gamma chi of eq (26)/(40), laws (28)/(42),
    and the FLS weights W of eq (22) (w_rate > 0).

    ``compute`` returns the channel input Gamma_hat * chi; ``adapt`` advances hat-lambda,
    hat-Gamma and W over dt. ``at_bound[name]`` counts the samples at which the projection of
    that estimate was active (its unprojected update left the allowed set); ``samples`` counts
    the adapt calls.
    """

    def __init__(self, g: LoopGains):
        self.g = g
        self._for = None  # (gains, dt) the constants below were computed for
        self.reset()

    def _constants(self, dt: float) -> None:
        g = self.g
        self._decay_lambda = leaky_decay(g.k_lambda_rate, g.k_lambda_leak, dt)
        self._decay_gamma = leaky_decay(g.k_gamma_rate, g.k_gamma_leak, dt)
        self._decay_w = leaky_decay(1.0 / g.w_rate, g.w_leak / g.w_rate, dt) if g.w_rate > 0 else None
        self._for = (g, dt)

    def reset(self) -> None:
        g = self.g
        self.lambda_hat = g.lambda0 if g.adaptive else 0.0
        self.gamma_hat = g.gamma0
        self.weights = None  # W of eq (22), sized on the first basis vector
        self._kappa = 0.0
        self._chi = 0.0
        self._e = 0.0
        self._phi = None
        self.samples = 0
        self.at_bound = dict.fromkeys(ESTIMATES, 0)

    def fls_output(self, phi) -> float:
        """W^T phi(x) of eq (22) in chi units (0 without FLS weights)."""
        w = self.weights
        return sum(wi * pi for wi, pi in zip(w, phi)) if w is not None else 0.0

    def compute(self, e: float, beta_dot: float, damping: float, extra: float = 0.0, phi=None) -> float:
        """Input for error e (u_ze or r_se), filtered-reference derivative beta_dot,
        damping term gamma (eq 23-24/37-38), the extra coupling term of the
        UAV channels (-x_ae etc. in eq 27/41) and the FLS basis phi(x) of eq (5) (with w_rate > 0)."""
        g = self.g
        kappa = damping * damping / (2.0 * g.a * g.a)  # kappa = gamma^2 / (2 a^2)
        chi = -g.k * e + beta_dot - self.lambda_hat * kappa * e + extra  # eq (27)/(41)
        if g.w_rate > 0.0 and phi is not None:
            if self.weights is None:
                self.weights = [0.0] * len(phi)
            chi += self.fls_output(phi)  # + W^T phi, eq (22): the FLS estimate of the unknown f
            self._phi = phi
        self._kappa, self._chi, self._e = kappa, chi, e
        return self.gamma_hat * chi  # eq (26)/(40): input = Gamma chi

    def adapt(self, dt: float, saturated: bool = False) -> None:
        """Advance the estimates over dt; held while the channel's actuator is at its limit
        (``saturated``: the plant did not get Gamma chi, so the error says nothing about the
        estimates; adapting would wind them up)."""
        g, e = self.g, self._e
        self.samples += 1
        if not g.adaptive or saturated:
            return
        f = self._for
        if f is None or f[0] is not g or f[1] != dt:
            self._constants(dt)
        bound = self.at_bound
        # eq (28)/(42), lambda: mu_lambda e read as kappa e^2 (matches the proof, eq 45)
        lh = leaky_update(
            self.lambda_hat, g.lambda0, self._kappa * e * e, g.k_lambda_rate, g.k_lambda_leak, dt, self._decay_lambda
        )
        if not 0.0 <= lh <= g.lambda_max:
            bound["lambda"] += 1
            lh = min(max(lh, 0.0), g.lambda_max)
        self.lambda_hat = lh
        # eq (28)/(42), Gamma: forcing -chi e (sign that makes V_dot of eq 44 negative); hat-Gamma in
        # the channel's units (kg, kg m^2): docs/equations.md, "hat-Gamma", for the dimensionless reading
        gh = leaky_update(
            self.gamma_hat, g.gamma0, -self._chi * e, g.k_gamma_rate, g.k_gamma_leak, dt, self._decay_gamma
        )
        if not g.gamma_min <= gh <= g.gamma_max:
            bound["gamma"] += 1
            gh = min(max(gh, g.gamma_min), g.gamma_max)
        self.gamma_hat = gh
        phi = self._phi
        if phi is not None:
            # W_l' = w_rate (-phi_l e) - w_leak W_l: gradient law with sigma-modification (docs/equations.md)
            k_rate, k_leak, decay, w_max = 1.0 / g.w_rate, g.w_leak / g.w_rate, self._decay_w, g.w_max
            new = [leaky_update(w, 0.0, -p * e, k_rate, k_leak, dt, decay) for w, p in zip(self.weights, phi)]
            if any(abs(w) > w_max for w in new):
                bound["fls"] += 1
                new = [min(max(w, -w_max), w_max) for w in new]
            self.weights = new

    def estimates(self) -> dict:
        """The channel's estimates now: hat-lambda, hat-Gamma and W^T phi at the last input."""
        return {
            "lambda": self.lambda_hat,
            "gamma": self.gamma_hat,
            "fls": self.fls_output(self._phi) if self._phi is not None else 0.0,
        }


def adaptation_values(loops: dict) -> dict:
    """Diagnostics key-values of a controller's estimates: ``<channel>.<estimate>`` (value),
    ``<channel>.<estimate>.at_bound`` (samples at a projection bound) and ``samples`` (the
    saturated samples come from the bag's raw commands, analysis.runs.compute_metrics)."""
    out = {}
    for ch, loop in loops.items():
        est = loop.estimates()
        for n in ESTIMATES:
            out[f"{ch}.{n}"] = est[n]
            out[f"{ch}.{n}.at_bound"] = loop.at_bound[n]
    out["samples"] = next(iter(loops.values())).samples if loops else 0
    return out

"""Tests of the link modes: eq (8) hysteresis quantizer (relay form), the static event
trigger of [41] and pass-through [42] (reference sheet sections 3 and 6)."""

import math

import numpy as np
import pytest

from usvuav_control.factories import link as make_link
from usvuav_control.links.hysteresis import HysteresisQuantizer
from usvuav_control.links.pass_through import PassThrough
from usvuav_control.links.static_trigger import StaticEventTrigger
from usvuav_msgs_py.registry import PluginError

RHO, U_MIN = 0.85, 1.0e3
DELTA = (1.0 - RHO) / (1.0 + RHO)


def u_level(j):
    """u_j = rho^(1-j) u_min, computed here, not by the code under test."""
    return U_MIN * RHO ** (1 - j)


LEVEL_SET = np.array(sorted(v for j in range(1, 120) for v in (u_level(j), u_level(j) * (1 + DELTA))))


def in_level_set(q):
    if q == 0.0:
        return True
    return np.min(np.abs(LEVEL_SET - abs(q)) / LEVEL_SET) <= 1e-12


def changes(seq):
    """Number of changes of a delivered sequence; the link starts from 0."""
    return int(np.count_nonzero(np.diff(np.concatenate([[0.0], np.asarray(seq, float)]))))


def naive_quantizer(u):
    """Memoryless nearest-level quantizer on the same level set (no hysteresis)."""
    mag = np.abs(u)
    levels = np.concatenate([[0.0], LEVEL_SET])
    i = np.clip(np.searchsorted(levels, mag), 1, len(levels) - 1)
    lo, hi = levels[i - 1], levels[i]
    return np.sign(u) * np.where(mag - lo < hi - mag, lo, hi)


def random_inputs(n=20000, seed=0):
    rng = np.random.default_rng(seed)
    jumps = rng.choice([-1.0, 1.0], n) * U_MIN * 10 ** rng.uniform(-1.5, 4.0, n)  # arbitrary jumps
    walk = 2e4 + np.cumsum(rng.normal(0.0, 400.0, n))  # slow, noisy, sign changes
    return np.concatenate([jumps, walk])


@pytest.fixture
def q():
    return HysteresisQuantizer(RHO, U_MIN)


def test_delta_and_levels(q):
    assert q.delta == pytest.approx(DELTA, rel=1e-15)
    for j in range(1, 10):
        assert q.u_j(j) == pytest.approx(u_level(j), rel=1e-14)
    # u_j (1+delta)/(1-delta) = u_(j+1): the two level families interleave
    assert u_level(3) * (1 + DELTA) / (1 - DELTA) == pytest.approx(u_level(4), rel=1e-14)


def test_output_always_in_level_set(q):
    out = [q(u) for u in random_inputs()]
    bad = [o for o in out if not in_level_set(o)]
    assert not bad
    assert len(set(np.round(np.abs(out), 6))) > 20  # many different levels were visited


def test_sector_bound(q):
    # q = W u + H: 1-delta <= W <= 1+delta when q != 0; q = 0 only with |u| <= u_min
    tol = 1e-12
    n_nonzero = n_zero = 0
    for u in random_inputs(seed=1):
        out = q(u)
        if out != 0.0:
            w = out / u
            assert 1 - DELTA - tol <= w <= 1 + DELTA + tol, (u, out, w)
            n_nonzero += 1
        else:
            assert abs(u) <= U_MIN, (u, out)
            n_zero += 1
    assert n_nonzero > 1000 and n_zero > 100


def rising_thresholds(j_max):
    """Eq (8), rising: 0 -> u_1 above u_min; u_j -> u_j(1+delta) above u_j/(1-delta);
    u_j(1+delta) -> u_(j+1) above u_(j+1). Returns (threshold, level above it)."""
    out = []
    for j in range(1, j_max + 1):
        out.append((u_level(j), u_level(j)))
        out.append((u_level(j) / (1 - DELTA), u_level(j) * (1 + DELTA)))
    return out


def falling_thresholds(j_max):
    """Eq (8), falling: u_j(1+delta) -> u_j below u_j; u_j -> u_(j-1)(1+delta) (or 0)
    below u_j/(1+delta). Returns (threshold, level below it), highest first."""
    out = []
    for j in range(j_max, 0, -1):
        out.append((u_level(j), u_level(j)))
        out.append((u_level(j) / (1 + DELTA), u_level(j - 1) * (1 + DELTA) if j > 1 else 0.0))
    return out


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_rising_steps_exactly_at_eq8_thresholds(q, sign):
    eps = 1e-9
    prev = 0.0
    for thr, above in rising_thresholds(8):
        assert q(sign * thr * (1 - eps)) == pytest.approx(sign * prev, rel=1e-12, abs=0.0)
        assert q(sign * thr) == pytest.approx(sign * prev, rel=1e-12, abs=0.0)  # "<= threshold": hold
        assert q(sign * thr * (1 + eps)) == pytest.approx(sign * above, rel=1e-12)
        prev = above


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_falling_steps_at_eq8_thresholds(q, sign):
    eps = 1e-9
    q(sign * u_level(9) * 1.01)  # start on level u_9, then fall slowly
    assert q(sign * u_level(8) * (1 + DELTA) * 1.001) == pytest.approx(sign * u_level(8) * (1 + DELTA), rel=1e-12)
    prev = u_level(8) * (1 + DELTA)
    for thr, below in falling_thresholds(8):
        assert q(sign * thr * (1 + eps)) == pytest.approx(sign * prev, rel=1e-12, abs=0.0)
        assert q(sign * thr * (1 - eps)) == pytest.approx(sign * below, rel=1e-12, abs=0.0)
        prev = below


@pytest.mark.parametrize("case", ["u_j", "u_j/(1+delta)"])
def test_falling_at_exact_threshold_matches_eq8(q, case):
    q(u_level(3) * 1.01)  # level u_3
    assert q.output == pytest.approx(u_level(3), rel=1e-12)
    if case == "u_j":
        q(u_level(2) * 1.03)  # falls to u_2 (1+delta)
        assert q.output == pytest.approx(u_level(2) * (1 + DELTA), rel=1e-12)
        # eq (8): u_2 sgn(u) when u_2/(1+delta) < |u| <= u_2 and falling
        assert q(q.u_j(2)) == pytest.approx(u_level(2), rel=1e-12)
    else:
        # eq (8): u_2 (1+delta) sgn(u) when u_2 < |u| <= u_2/(1-delta) = u_3/(1+delta), falling
        assert q(q.u_j(3) / (1 + q.delta)) == pytest.approx(u_level(2) * (1 + DELTA), rel=1e-12)


def test_equal_input_holds(q):
    q(5e3)
    held = q.output
    for _ in range(10):
        assert q(5e3) == held  # du = 0: hold the previous output
    assert q.transmissions == 1


def test_small_oscillation_around_each_threshold_changes_at_most_once():
    k = np.arange(2000)
    wobble = 1e-3 * np.sin(2 * np.pi * k / 17.0)
    for direction, thresholds in (("rising", rising_thresholds(6)), ("falling", falling_thresholds(6))):
        for thr, _ in thresholds:
            q = HysteresisQuantizer(RHO, U_MIN)
            # approach the threshold monotonically from its own side
            start = thr * 0.5 if direction == "rising" else u_level(7) * 1.2
            for u in np.linspace(start, thr * (1 - 2e-3 if direction == "rising" else 1 + 2e-3), 50):
                q(u)
            before = q.transmissions
            for w in wobble:
                q(thr * (1 + w))
            assert q.transmissions - before <= 1, (direction, thr)
    # the same wobble around a midpoint of the naive quantizer chatters: the check can fail
    mid = 0.5 * (LEVEL_SET[5] + LEVEL_SET[6])
    assert changes(naive_quantizer(mid * (1 + wobble))) > 100


def test_random_walk_few_changes_compared_to_naive(q):
    rng = np.random.default_rng(0)
    n = 200_000
    u = 3e4 + np.cumsum(rng.normal(0.0, 100.0, n))
    out = np.array([q(v) for v in u])
    n_hyst = changes(out)
    assert n_hyst == q.transmissions
    assert n_hyst < 0.01 * n
    assert changes(naive_quantizer(u)) > 10 * n_hyst


def test_sign_change_goes_through_zero(q):
    ramp = np.linspace(5e3, -5e3, 2001)
    out = np.array([q(u) for u in ramp])
    signs = np.sign(out)
    nz = signs[signs != 0]
    assert nz[0] > 0 and nz[-1] < 0
    flips = np.nonzero(signs[1:] * signs[:-1] < 0)[0]
    assert flips.size == 0  # never straight from + to - between samples on a continuous ramp
    # a jump across zero restarts from level 0 on the new side (no held magnitude)
    for u in (-1.05e3, -1.1e3 / (1 - DELTA), -3e4):
        q.reset()
        q(5e4)
        assert q(u) == HysteresisQuantizer(RHO, U_MIN)(u) < 0.0
    q.reset()
    q(5e4)
    assert q(-1.05e3) == pytest.approx(-U_MIN, rel=1e-12)  # not -5e4's held level
    assert q(0.0) == 0.0


def test_transmissions_count_output_changes_exactly(q):
    u = random_inputs(n=5000, seed=7)
    out = [q(v) for v in u]
    assert q.transmissions == changes(out)
    assert q.transmissions > 100
    q.reset()
    assert q.transmissions == 0 and q.output == 0.0 and q.k == 0
    assert q(0.5 * U_MIN) == 0.0 and q.transmissions == 0  # staying at 0 sends nothing


@pytest.mark.parametrize("rho", [0.0, 1.0, -0.5, 1.5, math.nan, math.inf])
def test_invalid_rho_raises(rho):
    with pytest.raises(ValueError, match="rho"):
        HysteresisQuantizer(rho, U_MIN)


@pytest.mark.parametrize("u_min", [0.0, -1.0, math.nan, math.inf])
def test_invalid_u_min_raises(u_min):
    with pytest.raises(ValueError, match="u_min"):
        HysteresisQuantizer(RHO, u_min)


# --- static event trigger of [41] -------------------------------------------------


def test_static_trigger_first_sample_always_sent():
    t = StaticEventTrigger(d=0.5, m=1.0)
    assert t(0.3) == 0.3  # far below m, still sent: first sample
    assert t.transmissions == 1


def test_static_trigger_fires_exactly_at_the_rule():
    # |u - u_k| >= d |u| + m with d = 0.5, m = 1 and u_k = 10 (exact binary arithmetic):
    # rising, u - 10 >= 0.5 u + 1 <=> u >= 22; falling, 10 - u >= 0.5 u + 1 <=> u <= 6
    def sent_at_10():
        t = StaticEventTrigger(d=0.5, m=1.0)
        t(10.0)
        return t

    for u, fires in (
        (22.0, True),
        (22.0 + 1e-9, True),
        (22.0 - 1e-9, False),
        (21.0, False),
        (6.0, True),
        (6.0 - 1e-9, True),
        (6.0 + 1e-9, False),
        (8.0, False),
        (-4.0, True),
        (10.0, False),
    ):
        t = sent_at_10()
        assert t.fires(u) is fires, u
        assert t(u) == (u if fires else 10.0), u
        assert t.transmissions == (2 if fires else 1), u
        # rule check by hand
        assert (abs(u - 10.0) >= 0.5 * abs(u) + 1.0) is fires


def test_static_trigger_holds_then_resends():
    t = StaticEventTrigger(d=0.1, m=1e3)
    out = [t(u) for u in (1e5, 1.05e5, 1.1e5, 1.15e5, 1.2e5)]
    # |1.15e5 - 1e5| = 1.5e4 < 1.15e4 + 1e3? no: 1.5e4 >= 1.25e4 -> sent at 1.15e5
    assert out == [1e5, 1e5, 1e5, 1.15e5, 1.15e5]
    assert t.transmissions == 2
    t.reset()
    assert t.transmissions == 0 and t(7.0) == 7.0


@pytest.mark.parametrize("d,m", [(0.0, 1.0), (1.0, 1.0), (-0.1, 1.0), (0.1, 0.0), (0.1, -1.0)])
def test_static_trigger_invalid(d, m):
    with pytest.raises(ValueError):
        StaticEventTrigger(d, m)


# --- pass-through of [42] and the factory ----------------------------------------


def test_pass_through_counts_changes():
    p = PassThrough()
    seq = [0.0, 1.0, 1.0, 2.0, 2.0, 0.0, -3.5]
    assert [p(u) for u in seq] == seq
    assert p.transmissions == changes(seq) == 4


def test_make_link_modes():
    cfg = {"rho": RHO, "u_min": U_MIN, "trigger_d": 0.1, "trigger_m": 1e3}
    h = make_link("hysteresis", cfg)
    assert isinstance(h, HysteresisQuantizer) and h.rho == RHO and h.u_min == U_MIN
    s = make_link("static_trigger", cfg)
    assert isinstance(s, StaticEventTrigger) and (s.d, s.m) == (0.1, 1e3)
    assert isinstance(make_link("pass_through", cfg), PassThrough)
    with pytest.raises(
        PluginError, match="must be a registered link; known: .*hysteresis.*pass_through.*static_trigger"
    ):
        make_link("log", cfg)
    with pytest.raises(PluginError, match="did you mean `hysteresis`"):
        make_link("Hysteresis", cfg)

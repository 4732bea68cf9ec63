"""Link faults: loss, delay, jitter and outages, with the actuator's zero-order hold."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvuav_control.links.faults import FaultyChannel, LinkFaultParams


def drive(p, values, seed=1, dt=0.1):
    ch = FaultyChannel(p, np.random.default_rng(seed))
    return ch, [ch.send(k * dt, k, v) for k, v in enumerate(values)]


def test_no_fault_is_transparent():
    ch, out = drive(LinkFaultParams(), [1.0, 2.0, 3.0])
    assert out == [1.0, 2.0, 3.0] and ch.stats() == {
        "delivered": 3,
        "dropped": 0,
        "stale_discarded": 0,
        "late": 0,
        "held_steps": 0,
        "outage_steps": 0,
    }
    assert ch.age_steps() == 0


def test_loss_rate_matches_the_probability_and_the_hold_keeps_the_last_value():
    n, p = 20000, 0.2
    ch, out = drive(LinkFaultParams(loss_probability=p), list(range(1, n + 1)))
    s = ch.stats()
    assert s["delivered"] + s["dropped"] == n and s["held_steps"] == s["dropped"]
    # binomial: 5 standard deviations
    assert abs(s["dropped"] - n * p) < 5 * np.sqrt(n * p * (1 - p))
    # every output is the newest value that got through: never ahead of the input, never decreasing
    assert all(o <= k + 1 for k, o in enumerate(out)) and all(b >= a for a, b in zip(out, out[1:]))


def test_fixed_delay_shifts_the_signal():
    d = 3
    ch, out = drive(LinkFaultParams(delay_steps=d), [float(k) for k in range(10)])
    assert out[:d] == [0.0] * d  # nothing has arrived yet: the actuator holds its initial 0
    assert out[d:] == [float(k) for k in range(10 - d)]
    assert ch.stats()["late"] == 10 - d and ch.stats()["held_steps"] == d
    assert ch.age_steps() == d  # the value held at the last step was sent d steps before it


def test_jitter_never_applies_a_stale_packet():
    ch, out = drive(LinkFaultParams(delay_jitter_steps=4), [float(k) for k in range(2000)], seed=3)
    assert all(b >= a for a, b in zip(out, out[1:]))  # newest wins; overtaken packets are discarded
    s = ch.stats()
    assert s["late"] > 0 and s["stale_discarded"] > 0 and s["dropped"] == 0
    assert s["delivered"] + s["stale_discarded"] + len(ch.in_flight) == 2000


def test_outage_drops_exactly_the_window_and_holds():
    p = LinkFaultParams(outage_start_s=(1.0,), outage_end_s=(2.0,))
    ch, out = drive(p, [float(k) for k in range(40)])
    assert ch.stats()["outage_steps"] == 10 and ch.stats()["dropped"] == 10
    assert out[10:20] == [9.0] * 10 and out[20] == 20.0


@settings(max_examples=200, deadline=None, derandomize=True)
@given(
    loss=st.floats(0.0, 0.6),
    delay=st.integers(0, 4),
    jitter=st.integers(0, 3),
    n=st.integers(1, 300),
    outage=st.tuples(st.floats(0.0, 20.0), st.floats(0.0, 10.0)),
    seed=st.integers(0, 2**31 - 1),
)
def test_every_packets_fate_is_one_of_four_and_the_oldest_is_never_applied(loss, delay, jitter, n, outage, seed):
    """Each packet is delivered, dropped, stale_discarded or still in flight, exactly one; every
    step applies one packet or holds (delivered + held_steps = steps); a packet older than the
    one applied is never applied (the held value's send step never goes back); the age is the
    steps since the held value's packet was sent."""
    p = LinkFaultParams(loss, delay, jitter, (outage[0],), (outage[0] + outage[1] + 0.05,))
    ch = FaultyChannel(p, np.random.default_rng(seed))
    held_sent = []
    for k in range(n):
        v = ch.send(k * 0.1, k, float(k))  # the value is the step it was sent
        held_sent.append(ch.newest_sent)
        assert v == (float(ch.newest_sent) if ch.newest_sent >= 0 else 0.0)
        assert ch.age_steps() == k - ch.newest_sent
        assert ch.newest_sent <= k - delay or ch.newest_sent == -1
    s = ch.stats()
    assert s["delivered"] + s["dropped"] + s["stale_discarded"] + len(ch.in_flight) == n
    assert s["delivered"] + s["held_steps"] == n and s["late"] <= s["delivered"]
    assert all(b >= a for a, b in zip(held_sent, held_sent[1:]))
    assert s["delivered"] == len(set(held_sent) - {-1})


def test_same_seed_same_faults():
    p = LinkFaultParams(loss_probability=0.3, delay_jitter_steps=2)
    vals = [float(k) for k in range(500)]
    assert drive(p, vals, seed=7)[1] == drive(p, vals, seed=7)[1]
    assert drive(p, vals, seed=7)[1] != drive(p, vals, seed=8)[1]


@pytest.mark.parametrize(
    "override, needle",
    [
        ({"quantizer_channel": {"usv.faults.loss_probability": 1.0}}, "usv.faults.loss_probability"),
        ({"quantizer_channel": {"usv.faults.outage_start_s": [10.0], "usv.faults.outage_end_s": [5.0]}}, "outage"),
    ],
)
def test_bad_fault_parameters_are_named(override, needle):
    from usvuav_msgs_py.params import ConfigError, load_config

    with pytest.raises(ConfigError, match=needle):
        load_config(overrides=override)

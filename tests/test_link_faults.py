"""Link faults: loss, delay, jitter and outages, with the actuator's zero-order hold."""
import numpy as np
import pytest

from usvuav_control.links.faults import FaultyChannel, LinkFaultParams


def drive(p, values, seed=1, dt=0.1):
    ch = FaultyChannel(p, np.random.default_rng(seed))
    return ch, [ch.send(k * dt, k, v) for k, v in enumerate(values)]


def test_no_fault_is_transparent():
    ch, out = drive(LinkFaultParams(), [1.0, 2.0, 3.0])
    assert out == [1.0, 2.0, 3.0] and ch.stats() == {"delivered": 3, "dropped": 0, "late": 0, "outage_steps": 0}


def test_loss_rate_matches_the_probability_and_the_hold_keeps_the_last_value():
    n, p = 20000, 0.2
    ch, out = drive(LinkFaultParams(loss_probability=p), list(range(1, n + 1)))
    s = ch.stats()
    assert s["delivered"] + s["dropped"] == n
    # binomial: 5 standard deviations
    assert abs(s["dropped"] - n * p) < 5 * np.sqrt(n * p * (1 - p))
    # every output is the newest value that got through: never ahead of the input, never decreasing
    assert all(o <= k + 1 for k, o in enumerate(out)) and all(b >= a for a, b in zip(out, out[1:]))


def test_fixed_delay_shifts_the_signal():
    d = 3
    ch, out = drive(LinkFaultParams(delay_steps=d), [float(k) for k in range(10)])
    assert out[:d] == [0.0] * d  # nothing has arrived yet: the actuator holds its initial 0
    assert out[d:] == [float(k) for k in range(10 - d)]
    assert ch.stats()["late"] == 10 - d


def test_jitter_never_applies_a_stale_packet():
    ch, out = drive(LinkFaultParams(delay_jitter_steps=4), [float(k) for k in range(2000)], seed=3)
    assert all(b >= a for a, b in zip(out, out[1:]))  # newest wins; overtaken packets are dropped
    s = ch.stats()
    assert s["late"] > 0 and s["dropped"] > 0
    assert s["delivered"] + s["dropped"] + len(ch.in_flight) == 2000


def test_outage_drops_exactly_the_window_and_holds():
    p = LinkFaultParams(outage_start_s=(1.0,), outage_end_s=(2.0,))
    ch, out = drive(p, [float(k) for k in range(40)])
    assert ch.stats()["outage_steps"] == 10 and ch.stats()["dropped"] == 10
    assert out[10:20] == [9.0] * 10 and out[20] == 20.0


def test_same_seed_same_faults():
    p = LinkFaultParams(loss_probability=0.3, delay_jitter_steps=2)
    vals = [float(k) for k in range(500)]
    assert drive(p, vals, seed=7)[1] == drive(p, vals, seed=7)[1]
    assert drive(p, vals, seed=7)[1] != drive(p, vals, seed=8)[1]


@pytest.mark.parametrize("override, needle", [
    ({"quantizer_channel": {"usv.faults.loss_probability": 1.0}}, "usv.faults.loss_probability"),
    ({"quantizer_channel": {"usv.faults.outage_start_s": [10.0], "usv.faults.outage_end_s": [5.0]}}, "outage"),
])
def test_bad_fault_parameters_are_named(override, needle):
    from usvuav_msgs_py.params import ConfigError, load_config

    with pytest.raises(ConfigError, match=needle):
        load_config(overrides=override)

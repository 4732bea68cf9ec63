"""Message hygiene in the nodes: bad messages are dropped, counted and published on
/diagnostics; the node keeps working."""

import math
import time

import pytest
from conftest import overrides
from geometry_msgs.msg import PoseStamped, TwistStamped


def spin_for(ex, seconds, until=None):
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end and not (until and until()):
        ex.spin_once(timeout_sec=0.02)


def ship_inputs(node) -> dict:
    """Publishers of the USV controller's four lock-step inputs, on ``node``."""
    from usvuav_msgs_py import qos, topics

    return {
        "pose": node.create_publisher(PoseStamped, topics.USV_POSE, qos.LOOP),
        "twist": node.create_publisher(TwistStamped, topics.USV_TWIST, qos.LOOP),
        "ref_pose": node.create_publisher(PoseStamped, topics.USV_REF_POSE, qos.LOOP),
        "ref_twist": node.create_publisher(TwistStamped, topics.USV_REF_TWIST, qos.LOOP),
    }


@pytest.fixture
def usv_controller(ros_context):
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import WrenchStamped

    from usvuav_control.nodes.usv_controller_node import UsvControllerNode
    from usvuav_msgs_py import qos, topics
    from usvuav_msgs_py.runtime import make_executor

    node = UsvControllerNode(context=ros_context)
    test = rclpy.create_node("hygiene_test", context=ros_context)
    pubs = ship_inputs(test)
    got = {"cmd": [], "diag": []}
    test.create_subscription(WrenchStamped, topics.USV_CMD_RAW, got["cmd"].append, qos.LOOP)
    test.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, got["diag"].append, qos.LOOP)
    ex = make_executor(ros_context)
    ex.add_node(node)
    ex.add_node(test)
    yield node, pubs, got, ex
    node.destroy_node()
    test.destroy_node()


def good_step(pubs, t_ns, x=0.0):
    from usvuav_msgs_py import conversions as cv
    from usvuav_msgs_py import topics

    pubs["pose"].publish(cv.planar_pose(t_ns, x, 2000.0, 0.0, topics.MAP_FRAME))
    pubs["twist"].publish(cv.planar_twist(t_ns, 1.0, 0.0, 0.0, topics.USV_FRAME))
    pubs["ref_pose"].publish(cv.planar_pose(t_ns, x + 10.0, 2000.0, 0.0, topics.MAP_FRAME))
    pubs["ref_twist"].publish(cv.planar_twist(t_ns, 4.0, 0.0, 0.0, topics.LVS_FRAME))


BAD = [
    ("NaN in a pose", "non_finite", lambda cv, T, t: ("pose", cv.planar_pose(t, math.nan, 2000.0, 0.0, T.MAP_FRAME))),
    ("inf in a twist", "non_finite", lambda cv, T, t: ("twist", cv.planar_twist(t, math.inf, 0.0, 0.0, T.USV_FRAME))),
    ("wrong frame", "wrong_frame", lambda cv, T, t: ("pose", cv.planar_pose(t, 0.0, 2000.0, 0.0, "odom"))),
    ("stamp from the past", "stale_stamp", lambda cv, T, t: ("pose", cv.planar_pose(0, 0.0, 2000.0, 0.0, T.MAP_FRAME))),
    (
        "stamp from the far future",
        "future_stamp",
        lambda cv, T, t: ("pose", cv.planar_pose(t + 10**12, 0.0, 2000.0, 0.0, T.MAP_FRAME)),
    ),
]


@pytest.mark.parametrize("label, kind, make", BAD, ids=[b[0] for b in BAD])
def test_controller_drops_counts_and_reports_a_bad_message(usv_controller, label, kind, make):
    from usvuav_msgs_py import conversions as cv
    from usvuav_msgs_py import topics as T

    node, pubs, got, ex = usv_controller
    good_step(pubs, 0)
    spin_for(ex, 3.0, lambda: len(got["cmd"]) >= 1)
    assert len(got["cmd"]) == 1
    slot, msg = make(cv, T, 100_000_000)
    pubs[slot].publish(msg)
    spin_for(ex, 3.0, lambda: node.hygiene.counts[kind] >= 1)
    assert node.hygiene.counts[kind] == 1 and node.hygiene.rejected == 1
    # the controller also publishes its estimates every second: wait for the rejection's status
    spin_for(ex, 2.0, lambda: any(cv.diagnostic_values(d).get(kind) == "1" for d in got["diag"]))
    assert any(cv.diagnostic_values(d).get(kind) == "1" for d in got["diag"])
    # the node still works: the next good step gets its command, computed from good data only
    good_step(pubs, 100_000_000, x=0.4)
    spin_for(ex, 3.0, lambda: len(got["cmd"]) >= 2)
    assert len(got["cmd"]) == 2 and all(math.isfinite(v) for v in cv.unpack_ship_wrench(cv.stamped(got["cmd"][-1])))


def test_plant_rejects_an_infinite_command(ros_context):
    import rclpy
    from geometry_msgs.msg import WrenchStamped

    from usvuav_msgs_py import conversions as cv
    from usvuav_msgs_py import qos, topics
    from usvuav_msgs_py.runtime import make_executor
    from usvuav_sim.nodes.plant_node import PlantNode

    plant = PlantNode(
        context=ros_context,
        parameter_overrides=overrides({"wait_for_nodes": ["hygiene_test"], "startup_settle_s": 0.1}),
    )
    test = rclpy.create_node("hygiene_test", context=ros_context)
    pub = test.create_publisher(WrenchStamped, topics.USV_CMD, qos.LOOP)
    ex = make_executor(ros_context)
    ex.add_node(plant)
    ex.add_node(test)
    plant.recorder_ready = True
    t_end = time.monotonic() + 5.0
    while not plant.started and time.monotonic() < t_end:
        ex.spin_once(timeout_sec=0.02)
        plant.tick()
    assert plant.started
    pub.publish(cv.ship_wrench(0, math.inf, 0.0, topics.USV_FRAME))
    spin_for(ex, 3.0, lambda: plant.hygiene.counts["non_finite"] >= 1)
    assert plant.hygiene.counts["non_finite"] == 1 and plant.k == 0  # not integrated
    assert math.isfinite(plant.ship.x.sum())
    plant.destroy_node()
    test.destroy_node()


def test_restarted_controller_catches_up_on_replayed_history(usv_controller):
    """A respawned controller gets each topic's history (transient local) one topic after the
    other: poses far ahead of the last step it joined are not from the far future, and the
    current step still gets its command."""
    from usvuav_msgs_py import conversions as cv
    from usvuav_msgs_py import topics as T

    node, pubs, got, ex = usv_controller
    good_step(pubs, 0)
    spin_for(ex, 3.0, lambda: len(got["cmd"]) >= 1)
    assert len(got["cmd"]) == 1
    k_now = 1200  # 120 s of poses, more than the 60 s far-future horizon, before the rest
    for k in range(1, k_now + 1):
        pubs["pose"].publish(cv.planar_pose(k * 100_000_000, 0.1 * k, 2000.0, 0.0, T.MAP_FRAME))
    spin_for(ex, 10.0, lambda: node.sync.newest("pose") >= k_now * 100_000_000 or node.hygiene.rejected)
    t_now = k_now * 100_000_000
    pubs["twist"].publish(cv.planar_twist(t_now, 1.0, 0.0, 0.0, T.USV_FRAME))
    pubs["ref_pose"].publish(cv.planar_pose(t_now, 0.1 * k_now + 10.0, 2000.0, 0.0, T.MAP_FRAME))
    pubs["ref_twist"].publish(cv.planar_twist(t_now, 4.0, 0.0, 0.0, T.LVS_FRAME))
    spin_for(ex, 5.0, lambda: len(got["cmd"]) >= 2)
    assert node.hygiene.rejected == 0, node.hygiene.counts
    assert len(got["cmd"]) == 2 and cv.stamped(got["cmd"][-1]).t_ns == t_now


def test_with_ages_each_step_waits_for_the_ages_of_its_own_command_before(ros_context):
    """usv_controller.applied_ages (a link with faults): step k joins the ages of what the ship applied
    over step k-1 (/usv/cmd_age, stamped t_{k-1}) and waits for them only where it sent a command at
    k-1; a step after a missed one (a respawn, a step the plant gave up on) does not wait; ages past
    applied_max_age_s hold the law's estimates."""
    import rclpy
    from geometry_msgs.msg import WrenchStamped

    from usvuav_control.nodes.usv_controller_node import UsvControllerNode
    from usvuav_msgs_py import conversions as cv
    from usvuav_msgs_py import qos, topics
    from usvuav_msgs_py.runtime import make_executor

    node = UsvControllerNode(context=ros_context, parameter_overrides=overrides({"applied_ages": True}))
    test = rclpy.create_node("ages_test", context=ros_context)
    pubs = ship_inputs(test)
    age = test.create_publisher(WrenchStamped, topics.USV_CMD_AGE, qos.LOOP)
    cmds = []
    test.create_subscription(WrenchStamped, topics.USV_CMD_RAW, cmds.append, qos.LOOP)
    ex = make_executor(ros_context)
    ex.add_node(node)
    ex.add_node(test)
    dt = 100_000_000
    stamps = lambda: [cv.stamped(c).t_ns for c in cmds]  # noqa: E731
    try:
        good_step(pubs, 0)  # step 0: nothing before it to wait for
        spin_for(ex, 3.0, lambda: len(cmds) >= 1)
        assert stamps() == [0]
        good_step(pubs, dt)  # step 1 waits for the ages of step 0's command
        spin_for(ex, 1.0, lambda: len(cmds) >= 2)
        assert stamps() == [0]
        age.publish(cv.ship_wrench(0, 0.2, 5.0, topics.USV_FRAME))  # tau_r's applied value 5 s old
        spin_for(ex, 3.0, lambda: len(cmds) >= 2)
        assert stamps() == [0, dt]
        assert node.controller.held == {"tau_u": False, "tau_r": True}
        # step 2's command goes unanswered (the link rejected it): step 3 waits for its ages; the
        # plant, its command timeout past, moves on to step 4, which sent no command at step 3 and
        # so does not wait: the loop goes on
        age.publish(cv.ship_wrench(dt, 0.2, 0.3, topics.USV_FRAME))
        good_step(pubs, 2 * dt)
        spin_for(ex, 3.0, lambda: len(cmds) >= 3)
        assert stamps() == [0, dt, 2 * dt] and node.controller.held == {"tau_u": False, "tau_r": False}
        good_step(pubs, 3 * dt)
        spin_for(ex, 1.0, lambda: len(cmds) >= 4)
        assert stamps() == [0, dt, 2 * dt]
        good_step(pubs, 4 * dt)
        spin_for(ex, 3.0, lambda: len(cmds) >= 4)
        assert stamps() == [0, dt, 2 * dt, 4 * dt]
    finally:
        node.destroy_node()
        test.destroy_node()


def test_a_free_run_tick_with_a_reference_twist_a_step_old_counts_the_reference_late(ros_context):
    """The free run's controller takes each input's newest message stamped <= the tick; the guidance
    publishes the reference's pose and twist one after the other, so a tick can fall between them.
    The reference's age is its older part's: a tick with the pose of step k and the twist of step
    k - 1 counts as late (timing.reference_late; a free run with none is the lock-step's system)."""
    from usvuav_control.nodes.usv_controller_node import UsvControllerNode
    from usvuav_msgs_py import cdr, topics
    from usvuav_msgs_py import conversions as cv

    node = UsvControllerNode(context=ros_context, parameter_overrides=overrides({"free_run": True}))
    try:
        feed = {s.topic_name.lstrip("/"): s.callback for s in node.subscriptions}

        def step(t_ns, parts):
            msgs = {
                topics.USV_POSE: cv.planar_pose(t_ns, 0.0, 2000.0, 0.0, topics.MAP_FRAME),
                topics.USV_TWIST: cv.planar_twist(t_ns, 1.0, 0.0, 0.0, topics.USV_FRAME),
                topics.USV_REF_POSE: cv.planar_pose(t_ns, 10.0, 2000.0, 0.0, topics.MAP_FRAME),
                topics.USV_REF_TWIST: cv.planar_twist(t_ns, 4.0, 0.0, 0.0, topics.LVS_FRAME),
            }
            for topic in parts:
                feed[topic.lstrip("/")](msgs[topic])  # (CDR bytes, as the raw subscriptions take them)
            feed[topics.CLOCK.lstrip("/")](cdr.encode_clock(t_ns))

        every = (topics.USV_POSE, topics.USV_TWIST, topics.USV_REF_POSE, topics.USV_REF_TWIST)
        step(0, every)
        step(100_000_000, every)
        assert node.timing.values()["timing.reference_late"] == 0
        step(200_000_000, every[:3])  # the twist of step 2 not in yet
        v = node.timing.values()
        assert v["timing.reference_late"] == 1 and v["timing.reference_age_ms.max"] == 100.0, v
        assert node.last_tick == 200_000_000
    finally:
        node.destroy_node()


def test_the_free_runs_first_references_come_again_while_the_clock_stands_at_its_start(ros_context):
    """The references are volatile: a controller that matched the guidance after its first ones were
    sent never gets them, and the vehicle waits for the first command with its clock at 0, sending
    that clock again (a hang seen in the suite: a controller with no reference, a plant timing out).
    The guidance sends what it published while the clock stood at its start again with each repeat of
    it, and stops once the clock moves."""
    from usvuav_guidance.guidance_node import GuidanceNode
    from usvuav_msgs_py import cdr, topics
    from usvuav_msgs_py import conversions as cv

    node = GuidanceNode(context=ros_context, parameter_overrides=overrides({"free_run": True}))
    try:
        sent = []
        for pub in (node.pub_pose, node.pub_twist, node.pub_status):
            pub.publish = lambda data, topic=pub.topic_name: sent.append((topic, cdr.stamp_ns(data)))
        feed = {s.topic_name.lstrip("/"): s.callback for s in node.subscriptions}
        feed[topics.USV_POSE.lstrip("/")](cv.planar_pose(0, 0.0, 2000.0, 0.0, topics.MAP_FRAME))
        feed[topics.USV_TWIST.lstrip("/")](cv.planar_twist(0, 0.0, 0.0, 0.0, topics.USV_FRAME))
        clock = feed[topics.CLOCK.lstrip("/")]
        clock(cdr.encode_clock(0))
        first = list(sent)  # step 0 (the start) and step 1 (a step ahead of the clock)
        ref = topics.resolve(topics.USV_REF_POSE)
        assert [t for topic, t in first if topic == ref] == [0, 100_000_000]
        clock(cdr.encode_clock(0))  # the vehicle still waits for its first command
        assert sent[len(first) :] == first
        clock(cdr.encode_clock(50_000_000))  # its clock runs: nothing again
        clock(cdr.encode_clock(50_000_000))
        assert len(sent) == 2 * len(first)
    finally:
        node.destroy_node()

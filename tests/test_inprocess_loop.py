"""All five nodes in one process on one executor close the ship's loop (no DDS traffic
leaves the test's context)."""

import time

import numpy as np
import pytest
from conftest import overrides

SHORT_PATH = {"usv.waypoints_x": [0.0, 150.0, 250.0], "usv.waypoints_y": [2000.0, 2000.0, 1900.0]}


def build_system(ctx, bag_path, guidance_params=None):
    from usvuav_control.nodes.quantizer_channel_node import QuantizerChannelNode
    from usvuav_control.nodes.usv_controller_node import UsvControllerNode
    from usvuav_guidance.guidance_node import GuidanceNode
    from usvuav_sim.nodes.plant_node import PlantNode
    from usvuav_sim.nodes.recorder_node import RecorderNode

    rec = RecorderNode(context=ctx, parameter_overrides=overrides({"bag_path": str(bag_path)}))
    gui = GuidanceNode(context=ctx, parameter_overrides=overrides(guidance_params or SHORT_PATH))
    ctl = UsvControllerNode(context=ctx)
    lnk = QuantizerChannelNode(context=ctx)
    plant = PlantNode(context=ctx, parameter_overrides=overrides({"startup_settle_s": 0.2}))
    return [rec, gui, ctl, lnk, plant]


def spin_until(executor, nodes, wall_limit_s):
    """Spin like the process mains do (spin_once + each node's tick) until the plant is done."""
    plant = nodes[-1]
    ticks = [n.tick for n in nodes if hasattr(n, "tick")]
    t_end = time.monotonic() + wall_limit_s
    while not plant.done and time.monotonic() < t_end:
        executor.spin_once(timeout_sec=0.05)
        for tick in ticks:
            tick()
    return plant.done


def run_to_end(ctx, nodes, wall_limit_s):
    """nodes = [recorder, ..., plant] on one executor until the plant is done; then the
    recorder takes what is still queued and closes the bag, and every node is destroyed."""
    from usvuav_msgs_py.runtime import make_executor

    ex = make_executor(ctx)
    for n in nodes:
        ex.add_node(n)
    try:
        assert spin_until(ex, nodes, wall_limit_s), f"loop did not finish within {wall_limit_s} s wall"
        t_end = time.monotonic() + 2.0
        while time.monotonic() < t_end:
            ex.spin_once(timeout_sec=0.05)
    finally:
        nodes[0].close()
        for n in nodes:
            n.destroy_node()


def test_inprocess_closed_loop_few_hundred_steps(ros_context, tmp_path):
    from usvuav_sim.bag import reader as bagio

    nodes = build_system(ros_context, tmp_path / "bag")
    plant = nodes[-1]
    run_to_end(ros_context, nodes, 120.0)
    assert plant.finished and plant.lost_commands == 0
    steps = plant.k + 1
    assert 300 <= steps <= 2000  # the short path takes about 70 s of sim time
    data = bagio.read_bag(tmp_path / "bag", decoded=True)
    t_pose, ship = bagio.poses(data["/usv/pose"])
    t_cmd, cmd = bagio.wrenches(data["/usv/cmd"])
    assert len(t_pose) == steps and len(t_cmd) == steps
    assert np.all(np.diff(t_pose) == 100_000_000)  # one state per 0.1 s step, in order
    # the ship reaches the end of the short path
    assert np.hypot(ship[-1, 0] - 250.0, ship[-1, 1] - 1900.0) < 25.0


UAV_SHORT = {
    "uav.w_start_s_m": 20.0,
    "uav.w_end_s_m": 130.0,
    "uav.l_a_m": 30.0,
    "uav.w_set_m": 60.0,
    "uav.r_turn_m": 5.0,
    "uav.z_set_m": 10.0,
    "uav.climb_rate_mps": 1.0,
}


def test_inprocess_closed_loop_with_both_vehicles(ros_context, tmp_path):
    """Ship and drone, six nodes on one executor: the UAV separates, surveys, returns and
    meets the ship again on a short path."""
    from usvuav_control.nodes.quantizer_channel_node import QuantizerChannelNode
    from usvuav_control.nodes.uav_controller_node import UavControllerNode
    from usvuav_control.nodes.usv_controller_node import UsvControllerNode
    from usvuav_guidance.guidance_node import GuidanceNode
    from usvuav_sim.analysis.metrics import phase_start_times
    from usvuav_sim.bag import reader as bagio
    from usvuav_sim.nodes.plant_node import PlantNode
    from usvuav_sim.nodes.recorder_node import RecorderNode

    on = {"uav_enabled": True}
    nodes = [
        RecorderNode(context=ros_context, parameter_overrides=overrides({**on, "bag_path": str(tmp_path / "bag")})),
        GuidanceNode(context=ros_context, parameter_overrides=overrides({**on, **SHORT_PATH, **UAV_SHORT})),
        UsvControllerNode(context=ros_context),
        UavControllerNode(context=ros_context, parameter_overrides=overrides(on)),
        QuantizerChannelNode(context=ros_context, parameter_overrides=overrides(on)),
        PlantNode(
            context=ros_context,
            parameter_overrides=overrides(
                {
                    **on,
                    "startup_settle_s": 0.2,
                    "wait_for_nodes": ["guidance", "usv_controller", "uav_controller", "quantizer_channel", "recorder"],
                }
            ),
        ),
    ]
    plant = nodes[-1]
    run_to_end(ros_context, nodes, 180.0)
    assert plant.finished and plant.lost_commands == 0
    data = bagio.read_bag(tmp_path / "bag", decoded=True)
    t_a, uav = bagio.poses3d(data["/uav/pose"])
    t_l, lva = bagio.poses3d(data["/uav/reference/pose"])
    assert len(t_a) == plant.k + 1
    n = len(t_a)
    err = np.hypot(uav[:, 0] - lva[:n, 0], uav[:, 1] - lva[:n, 1])
    assert np.mean(err) < 5.0 and np.max(np.abs(uav[50:, 2] - lva[50:n, 2])) < 2.0
    status = bagio.diagnostics(data["/guidance/status"], "guidance")
    phases = list(phase_start_times([(t / 1e9, v["phase"]) for t, v in status]))
    assert phases == ["accompany", "separate", "survey", "return", "rendezvous", "accompany_again"]
    # the detour really left the ship's path: at its farthest the UAV was about L_a off the first leg
    assert np.max(uav[:, 1] - 2000.0) > 0.8 * UAV_SHORT["uav.l_a_m"]


@pytest.mark.parametrize(
    "order",
    [
        ("clock", "uav", "uav_twist", "pose", "twist"),
        ("pose", "twist", "clock", "uav_twist", "uav"),
        ("uav", "clock", "twist", "pose", "uav_twist"),
    ],
)
def test_guidance_starts_from_the_ship_in_any_arrival_order(ros_context, order):
    """With the drone, the step-0 clock and UAV pose may arrive before the ship's first state (a
    multi-threaded DDS delivery order): the guidance waits for the ship's and the drone's states,
    places the LVS ahead of the ship and the LVA on the drone, then runs the joined step; its
    references are stamped 0 and dt."""
    from usvuav_guidance.guidance_node import GuidanceNode
    from usvuav_msgs_py import conversions as cv
    from usvuav_msgs_py import topics as T

    node = GuidanceNode(
        context=ros_context, parameter_overrides=overrides({"uav_enabled": True, **SHORT_PATH, **UAV_SHORT})
    )
    got = []
    from geometry_msgs.msg import PoseStamped

    node.create_subscription(PoseStamped, T.USV_REF_POSE, lambda m: got.append(m), 10)
    ship = (-10.0, 2001.0, 0.3, 0.0, 0.0, 0.0)
    msgs = {
        "clock": lambda: node.on_clock(cv.clock_msg(0)),
        "uav": lambda: node.on_uav_pose(cv.uav_pose(0, -5.0, 2005.0, 0.0, 0.0, 0.0, 0.0, T.MAP_FRAME)),
        "pose": lambda: node._ship_cb("pose", 7)(cv.planar_pose(0, ship[0], ship[1], ship[2], T.MAP_FRAME)),
        "twist": lambda: node._ship_cb("twist", 6)(cv.planar_twist(0, 0.0, 0.0, 0.0, T.USV_FRAME)),
        "uav_twist": lambda: node._ship_cb("uav_twist", 6)(cv.planar_twist(0, 0.0, 0.0, 0.0, T.UAV_FRAME)),
    }
    try:
        for name in order:
            msgs[name]()
            if node.lvs is None:
                assert node.k == 0  # nothing ran before the ship's and the drone's states
        assert node.lvs is not None and node.k == 1  # placed, and the joined step 0 advanced it
        d = node.cfg["usv.start_ahead_m"]
        x0, y0 = ship[0] + d * np.cos(ship[2]), ship[1] + d * np.sin(ship[2])
        s = node.lvs.state()
        assert np.hypot(s.x - x0, s.y - y0) < node.lvs.u_d * 0.1 + 1e-9  # one step from its start
        a = node.lva.state()
        assert np.hypot(a.x + 5.0, a.y - 2005.0) < 0.01  # the LVA begins on the drone (-5, 2005)
    finally:
        node.destroy_node()

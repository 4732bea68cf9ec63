"""The benchmark writes what it measured (numbers only: no speed is asserted here)."""

import json
import subprocess
import sys

import pytest

from usvuav_sim.bench import cores, full_system, stats

pytestmark = pytest.mark.slow


def test_ratios_from_the_blocks():
    r = {
        "floor": {"steps_per_s": 1000.0},
        "full_system": {"steps_per_s": 250.0},
        "single_process": {"steps_per_s": 1000.0},
        "cores": {"steps_per_s": 5000.0},
    }
    assert stats.ratios(r) == {
        "full_system_over_floor": 0.25,
        "single_process_over_full_system": 4.0,
        "cores_over_full_system": 20.0,
    }
    assert stats.ratios({"cores": {"steps_per_s": 5000.0}}) == {}  # nothing to compare with


def test_quick_cores_block_and_machine(tmp_path):
    out = tmp_path / "sub" / "bench.json"  # the folder does not exist yet
    p = subprocess.run(
        [sys.executable, "-m", "usvuav_sim.bench", "--quick", "--only", "cores", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads(out.read_text())
    assert r["machine"]["cores"] >= 1 and r["versions"]["rclpy"]
    c = r["cores"]
    assert c["finished"] and not c["rclpy_imported"] and c["steps_per_s"] > 0
    assert "cores, plain Python" in p.stdout


def test_quick_viz_block_counts_what_the_viewer_got(tmp_path):
    """The viz row: the full system with --viz and a viewer reading every topic; the lock-step
    loses no step, and the viewer got at least one message per step of each per-step topic."""
    import os

    from conftest import free_domain_id

    from usvuav_msgs_py import topics

    out = tmp_path / "bench.json"
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(71)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    p = subprocess.run(
        [sys.executable, "-m", "usvuav_sim.bench", "--quick", "--only", "viz", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    v = json.loads(out.read_text())["viz"]
    assert v["returncode"] == 0 and v["bag_complete"] and v["steps"] == 832
    seen = v["viewer"]
    assert seen["error"] is None and seen["topics_subscribed"] == len(topics.recorded_topics(uav=False))
    # the viewer subscribes while the nodes discover each other (seconds before step 0: at most a
    # few steps can pass first), its backlog holds 1024 messages: the per-step topics arrive whole
    # from its subscription on, one time update per /clock
    n = seen["per_topic"]["/clock"]
    assert 0.9 * 832 <= n <= 832 and abs(seen["per_topic"]["/usv/pose"] - n) <= 1
    assert seen["time_messages"] == n
    assert "full system + --viz + viewer" in p.stdout


def _env(offset: int) -> dict:
    import os

    from conftest import free_domain_id

    return dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(offset)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


def test_ratio_to_the_floor_graph():
    r = {"floor_graph": {"steps_per_s": 800.0}, "full_system": {"steps_per_s": 600.0}}
    assert stats.ratios(r) == {"full_system_over_floor_graph": 0.75}


def test_the_pairs_median_is_the_ratio_to_the_floor_graph():
    """Each floor-graph run with the full-system run beside it: the ratio is the pairs' median (a
    failed pair left out), the two blocks' ratio kept beside it."""
    ok, fs = {"all_done": True}, {"returncode": 0}
    runs = [
        {"steps_per_s": 1000.0, **ok, "paired_full_system": {"steps_per_s": 700.0, **fs}},
        {"steps_per_s": 800.0, **ok, "paired_full_system": {"steps_per_s": 720.0, **fs}},
        {"steps_per_s": 900.0, **ok, "paired_full_system": {"steps_per_s": None, "returncode": 1}},  # failed
        {"steps_per_s": 500.0, **ok, "paired_full_system": {"steps_per_s": 400.0, **fs}},
        {"steps_per_s": 1200.0, **ok},
    ]  # no pair
    assert stats.pair_ratios(runs) == [0.7, 0.9, None, 0.8, None]
    # a full system that exited non-zero, a floor graph that lost a message: no ratio
    assert stats.pair_ratios(
        [
            {"steps_per_s": 1000.0, **ok, "paired_full_system": {"steps_per_s": 700.0, "returncode": 2}},
            {"steps_per_s": 1000.0, "all_done": False, "paired_full_system": {"steps_per_s": 700.0, **fs}},
        ]
    ) == [None, None]
    r = {
        "floor_graph": {"steps_per_s": 900.0, "pair_ratios": stats.pair_ratios(runs)},
        "full_system": {"steps_per_s": 450.0},
    }
    assert stats.ratios(r) == {"full_system_over_floor_graph": 0.8, "full_system_over_floor_graph_blocks": 0.5}
    # without the full-system block the pairs still give the ratio
    assert stats.ratios({"floor_graph": r["floor_graph"]}) == {"full_system_over_floor_graph": 0.8}
    # an even count: the lower middle pair, one that was measured (not the mean of two)
    assert stats.ratios({"floor_graph": {"pair_ratios": [0.5, 0.9, None, 0.7, 0.6]}}) == {
        "full_system_over_floor_graph": 0.6
    }


def test_the_cores_work_goes_to_the_node_that_computes_it():
    us = {
        "environment": 40.0,
        "guidance": 55.0,
        "usv_controller": 23.0,
        "uav_controller": 29.0,
        "quantizers": 3.5,
        "ship_model": 22.0,
        "uav_model": 27.0,
    }
    w = cores.cores_work_by_node(us)
    assert w == {
        "plant": 89.0,
        "guidance": 55.0,
        "usv_controller": 23.0,
        "uav_controller": 29.0,
        "quantizer_channel": 3.5,
        "recorder": 0.0,
    }
    assert sum(w.values()) == sum(us.values())  # every microsecond once
    # the ship alone: no drone in the cores, none in the nodes
    assert cores.cores_work_by_node({"guidance": 50.0, "ship_model": 20.0})["uav_controller"] == 0.0
    # every part the cores time has its node; one without is refused, not dropped
    from usvuav_sim.run.closed_loop import PARTS

    assert sum(cores.cores_work_by_node(dict.fromkeys(PARTS, 1.0)).values()) == len(PARTS)
    with pytest.raises(ValueError, match=r"cores parts without a node: \['wind_model'\]"):
        cores.cores_work_by_node({"wind_model": 3.0})


def test_the_ceilings_are_medians_of_the_floor_graphs_variants():
    """Each variant against the floor graph of its own repeat; a run that lost a message gives no
    ratio; the full system against the bare nodes of its repeat."""
    ok = {"all_done": True}
    runs = [
        {
            "steps_per_s": 1000.0,
            **ok,
            "with_cores": {"steps_per_s": 850.0, **ok},
            "bare_nodes": {"steps_per_s": 800.0, **ok},
            "paired_full_system": {"steps_per_s": 720.0, "returncode": 0},
        },
        {"steps_per_s": 800.0, **ok, "with_cores": {"steps_per_s": None, "all_done": False}},
        {
            "steps_per_s": 900.0,
            **ok,
            "with_cores": {"steps_per_s": 810.0, **ok},
            "bare_nodes": {"steps_per_s": 600.0, **ok},
        },  # its full system missing
        {"steps_per_s": 500.0, **ok},
        {
            "steps_per_s": 700.0,
            **ok,
            "bare_nodes": {"steps_per_s": 650.0, "all_done": False},
            "paired_full_system": {"steps_per_s": 600.0, "returncode": 0},
        },
    ]  # the bare nodes lost a message
    assert stats.variant_ratios(runs, "with_cores") == [0.85, None, 0.9, None, None]
    assert stats.variant_ratios(runs, "bare_nodes") == [0.8, None, 0.667, None, None]
    assert stats.full_system_over_bare_nodes(runs) == [0.9, None, None, None, None]
    fg = {
        "with_cores_ratios": [0.85, None, 0.9],
        "bare_nodes_ratios": [0.8, 0.667],
        "full_system_over_bare_nodes": [0.9, None, 0.95],
    }
    assert stats.ratios({"floor_graph": fg}) == {
        "floor_graph_with_cores_over_floor_graph": 0.85,
        "bare_nodes_over_floor_graph": 0.667,
        "full_system_over_bare_nodes": 0.9,
    }


def test_the_median_interval_is_the_sign_test_interval():
    """Distribution-free: the order statistics of a binomial(n, 1/2) coverage of at least 95 % (the
    textbook ranks: n = 10 -> 2nd and 9th, n = 30 -> 10th and 21st); with 5 values the extremes at
    93.75 %, the most 5 values can give."""
    from usvuav_sim.bench.stats import median_interval

    assert median_interval([5.0, 1.0, 4.0, 2.0, 3.0]) == (1.0, 5.0, 0.9375)
    lo, hi, c = median_interval(list(range(10, 0, -1)) + [None])
    assert (lo, hi) == (2, 9) and c == pytest.approx(1 - 2 * 11 / 1024)
    lo, hi, c = median_interval(list(range(1, 31)))
    assert (lo, hi) == (10, 21) and 0.95 <= c < 0.96
    assert median_interval([None]) is None
    r = {"floor_graph": {"pair_ratios": [0.6, 0.5, None, 0.7, 0.65, 0.55], "bare_nodes_ratios": [0.6]}}
    assert stats.ratio_intervals(r) == {
        "full_system_over_floor_graph": [0.5, 0.7, 0.9375],
        "bare_nodes_over_floor_graph": [0.6, 0.6, 0.0],
    }


def test_the_io_encoders_give_the_real_bytes_back():
    """``floor_graph --io`` packs every publication again from one real message's values: with that
    message's stamp, the same bytes (stamped types of 3, 6 and 7 values, the status, the clock)."""
    from usvuav_msgs_py import cdr
    from usvuav_sim.bench.floor_graph import io_codec

    t = 12_300_000_000
    for type_name, data in (
        ("geometry_msgs/msg/PoseStamped", cdr.encode(t, "map", (1.0, 2.0, 3.0, 0.0, 0.0, 0.6, 0.8))),
        ("geometry_msgs/msg/WrenchStamped", cdr.encode(t, "usv_base_link", (7.5e5, 0, 0, 0, 0, -4e5))),
        ("geometry_msgs/msg/Vector3Stamped", cdr.encode(t, "usv_base_link", (0.5, -0.1, 0.02))),
        (
            "diagnostic_msgs/msg/DiagnosticArray",
            cdr.encode_diagnostics(t, "guidance", {"finished": "False", "s_m": "12.5"}),
        ),
        ("rosgraph_msgs/msg/Clock", cdr.encode_clock(t)),
    ):
        assert io_codec(type_name, data)(t) == data, type_name
    # another step's stamp: the same values under it
    later = io_codec("geometry_msgs/msg/PoseStamped", cdr.encode(t, "map", (1.0,) * 7))(t + 100_000_000)
    assert cdr.decode(later, 7) == (t + 100_000_000, "map", (1.0,) * 7)


def test_the_bare_nodes_refuse_what_they_cannot_replay():
    """``--io`` is checked before anything starts: an input a node (not the sink) cannot decode, or a
    traced message its encoder does not give back, is refused with the topic's name."""
    from usvuav_msgs_py import cdr
    from usvuav_sim.bench.floor_graph import io_encoders

    pose = cdr.encode(5_000_000_000, "map", (1.0,) * 7)
    node = {
        "rule": "join",
        "inputs": [{"topic": "/usv/pose", "type": "geometry_msgs/msg/PoseStamped"}],
        "outputs": [{"topic": "/usv/reference/pose", "type": "geometry_msgs/msg/PoseStamped", "data": pose.hex()}],
    }
    assert io_encoders(node)["/usv/reference/pose"](5_000_000_000) == pose
    errors = {**node, "inputs": [{"topic": "/usv/errors", "type": "geometry_msgs/msg/Vector3Stamped"}]}
    with pytest.raises(ValueError, match=r"no decoder for /usv/errors \(geometry_msgs/msg/Vector3Stamped\)"):
        io_encoders(errors)
    io_encoders({**errors, "rule": "sink", "outputs": []})  # the recorder decodes nothing
    bad = {**node, "outputs": [{**node["outputs"][0], "data": (pose[:-8] + bytes(7)).hex()}]}  # cut short
    with pytest.raises(ValueError, match=r"/usv/reference/pose .* does not encode to its traced bytes"):
        io_encoders(bad)


def test_burn_cpu_spends_this_threads_cpu():
    """The floor graph's stand-in for a core's arithmetic: at least the CPU asked, in this thread."""
    import time

    from usvuav_sim.bench.floor_graph import burn_cpu

    t0 = time.thread_time_ns()
    burn_cpu(3000.0)
    assert time.thread_time_ns() - t0 >= 3_000_000


def test_the_capped_scenario_is_the_scenario_with_max_steps(tmp_path):
    """The pairs' full system: the same scenario, loaded the way the launcher loads it, stopping after
    as many steps as the floor graph runs."""
    from usvuav_msgs_py.params import load_config

    f = full_system.capped_scenario_file("mission", 3200, tmp_path)
    capped, full = load_config(str(f)), load_config("mission")
    assert capped["plant"]["max_steps"] == 3200 and full["plant"]["max_steps"] > 3200
    capped["plant"]["max_steps"] = full["plant"]["max_steps"]
    assert capped == full


def test_topic_graph_rules_from_a_trace():
    """A made-up trace: a source one step ahead (joins its two inputs, /diag every 2 steps), a
    node that passes each input through, a sink; the rules and counts come out of the trace alone."""
    from usvuav_sim.bench.floor_graph import delivered_per_step, topic_graph

    dt = 100
    q = {"history": "KEEP_LAST", "depth": 10, "reliability": "RELIABLE", "durability": "TRANSIENT_LOCAL"}
    ends = [
        {"node": n, "kind": k, "topic": t, "type": "std_msgs/msg/X", "qos": q, "raw": True}
        for n, k, t in (
            ("src", "pub", "/a"),
            ("src", "pub", "/b"),
            ("src", "pub", "/diag"),
            ("src", "sub", "/a2"),
            ("src", "sub", "/b2"),
            ("fwd", "sub", "/a"),
            ("fwd", "sub", "/b"),
            ("fwd", "pub", "/a2"),
            ("fwd", "pub", "/b2"),
            ("sink", "sub", "/a"),
            ("sink", "sub", "/diag"),
        )
    ]
    pubs, dels = [], []
    for k in range(12):
        t = k * dt
        for topic in ("/a", "/b"):
            pubs.append(("src", topic, t, 4, ("/b2", t - dt) if k else None))
            dels += [("fwd", topic, t), ("sink", topic, t)] if topic == "/a" else [("fwd", topic, t)]
        if k % 2 == 0:
            pubs.append(("src", "/diag", t, 9, ("/b2", t - dt) if k else None))
            dels.append(("sink", "/diag", t))
        for topic, out in (("/a", "/a2"), ("/b", "/b2")):
            pubs.append(("fwd", out, t, 4, (topic, t)))
            dels.append(("src", out, t))
    samples = {f"{n} {t}": "00" * 4 for n, t in (("src", "/a"), ("src", "/b"), ("fwd", "/a2"), ("fwd", "/b2"))}
    samples["src /diag"] = "00" * 9
    g = topic_graph(
        {
            "dt_ns": dt,
            "nodes": ["src", "fwd", "sink"],
            "endpoints": ends,
            "publications": pubs,
            "deliveries": dels,
            "samples": samples,
        },
        2,
        10,
    )
    n = g["nodes"]
    assert (n["src"]["rule"], n["src"]["lead"], n["fwd"]["rule"], n["fwd"]["lead"], n["sink"]["rule"]) == (
        "join",
        1,
        "pass",
        0,
        "sink",
    )
    assert n["fwd"]["passes"] == {"/a": ["/a2"], "/b": ["/b2"]}
    assert [(o["topic"], o["every"], o["phase"], o["size"]) for o in n["src"]["outputs"]] == [
        ("/a", 1, 0, 4),
        ("/b", 1, 0, 4),
        ("/diag", 2, 0, 9),
    ]
    assert g["totals"] == {
        "publications_per_step": 4,
        "deliveries_per_step": 5,
        "periodic_publications_per_step": 0.5,
        "periodic_deliveries_per_step": 0.5,
        "bytes_per_step": 16,
    }
    assert g["topics"]["/a"]["subscribers"] == ["fwd", "sink"] and g["clock_owner"] is None
    counts = [
        {"node": "src", "published": {"/a": 9, "/b": 9, "/diag": 4}, "delivered": {"/a2": 8, "/b2": 8}},
        {"node": "fwd", "published": {"/a2": 8, "/b2": 8}, "delivered": {"/a": 9, "/b": 9}},
        {"node": "sink", "published": {}, "delivered": {"/a": 8, "/diag": 3}},
    ]
    assert delivered_per_step(counts, g, 8) == {"publications_per_step": 4.0, "deliveries_per_step": 5.0}


def test_the_real_nodes_make_17_publications_and_33_deliveries_a_step():
    """The mission's graph traced from the real nodes: the counts issue 15 names (16 and 32, and
    since then /usv/errors to the recorder), who joins what; the path and its markers, published
    once at the start, are not part of a step."""
    p = subprocess.run(
        [sys.executable, "-m", "usvuav_sim.bench.floor_graph", "--trace", "mission"],
        env=_env(41),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    g = json.loads(p.stdout.strip().splitlines()[-1])
    assert g["totals"]["publications_per_step"] == 17 and g["totals"]["deliveries_per_step"] == 33
    assert {"/usv/path", "/guidance/markers"}.isdisjoint(g["topics"]) and g["topics"]["/usv/errors"]["subscribers"] == [
        "recorder"
    ]
    rules = {n: (v["rule"], v["lead"]) for n, v in g["nodes"].items()}
    assert rules == {
        "recorder": ("sink", 0),
        "guidance": ("join", 1),
        "usv_controller": ("join", 0),
        "uav_controller": ("join", 0),
        "quantizer_channel": ("pass", 0),
        "plant": ("join", 1),
    }
    t = g["topics"]
    assert sorted(t["/guidance/status"]["subscribers"]) == ["plant", "quantizer_channel", "recorder"]
    assert sorted(t["/uav/pose"]["subscribers"]) == ["guidance", "recorder", "uav_controller"]
    assert t["/usv/disturbance"]["subscribers"] == ["recorder"] and g["clock_owner"] == "plant"
    # (the guidance's /diagnostics only when the LVS passes a waypoint: not a step's publication)
    assert set(t["/diagnostics"]["publishers"]) == {
        "plant",
        "guidance",
        "usv_controller",
        "uav_controller",
        "quantizer_channel",
    }
    loop = [o for v in g["nodes"].values() for o in v["outputs"] if o["topic"] != "/diagnostics"]
    assert all(o["qos"]["reliability"] == "RELIABLE" and o["qos"]["depth"] == 10000 for o in loop)
    assert {o["topic"]: o["size"] for o in loop}["/clock"] == 12


def test_quick_floor_graph_and_campaign_blocks(tmp_path):
    """The two blocks in a quick form: every message of every step delivered in the floor graph,
    the campaign run whole with 1 and with 2 workers, the pair twice (their speed is only measured,
    not asserted; the ratio reported is the lower median of the pairs')."""
    out = tmp_path / "bench.json"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "usvuav_sim.bench",
            "--quick",
            "--only",
            "floor_graph,campaign",
            "--floor-steps",
            "300",
            "--campaign-runs",
            "2",
            "--campaign-repeats",
            "2",
            "--out",
            str(out),
        ],
        env=_env(43),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads(out.read_text())
    fg = r["floor_graph"]
    assert fg["all_done"] and fg["steps"] == 300 and fg["steps_per_s"] > 0
    # the guide's benchmark page is this bench.json's table, row by row (usvuav-docs results --bench)
    from usvuav_sim.bench.table import _rows
    from usvuav_sim.docs.bench import page

    text = page(r, "usvuav-docs results x --bench bench.json", [])
    for row in _rows(r):
        assert "| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" in text, row
    assert f"{r['machine']['cores']} cores" in text
    totals = fg["graph"]["totals"]
    # ship_short (no drone): 9 and 18, and /usv/errors to the recorder
    assert (totals["publications_per_step"], totals["deliveries_per_step"]) == (10, 19)
    assert [(x["publications_per_step"], x["deliveries_per_step"]) for x in fg["runs"]] == [(10.0, 19.0)]
    assert {"graph_plant", "graph_recorder", "graph_usv_controller"} <= set(fg["lockstep_cpu"]["processes"])
    # each repeat once more with the cores' arithmetic: the ship's nodes work, the recorder does not
    wc = fg["with_cores_us_per_step"]
    assert wc["plant"] > 0 and wc["guidance"] > 0 and wc["usv_controller"] > 0 and wc["recorder"] == 0
    wr = fg["runs"][0]["with_cores"]
    assert wr["all_done"] and wr["steps_per_s"] > 0
    assert {"graph_plant", "graph_guidance"} <= set(wr["processes"])
    assert all(p["cpu_ms_per_step"] >= p["main_ms_per_step"] > 0 for p in wr["processes"].values())
    assert r["ratios"]["floor_graph_with_cores_over_floor_graph"] == fg["with_cores_ratios"][0] > 0
    # and as the bare nodes: the messages decoded, encoded and (the recorder) written to a bag
    assert fg["runs"][0]["bare_nodes"]["all_done"] and fg["runs"][0]["bare_nodes"]["steps_per_s"] > 0
    assert r["ratios"]["bare_nodes_over_floor_graph"] == fg["bare_nodes_ratios"][0] > 0
    # one repeat: its interval is the one value, with no coverage
    x = fg["bare_nodes_ratios"][0]
    assert r["ratio_intervals"]["bare_nodes_over_floor_graph"] == [x, x, 0.0]
    c = r["campaign"]
    for n in ("1", "2"):
        b = c["by_workers"][n]
        assert (b["workers"], b["runs"], b["done"], b["failed"]) == (int(n), 2, 2, 0)
        assert b["steps_per_run"] == 100 and b["runs_per_min"] > 0 and b["overhead"]["ms_per_task"] > 0
    assert c["two_over_one"] == round(c["runs_per_min_2_workers"] / c["runs_per_min_1_worker"], 3)
    assert c["repeats"] == 2 and None not in c["two_over_one_pairs"] and len(c["two_over_one_pairs"]) == 2
    assert c["two_over_one"] == min(c["two_over_one_pairs"])  # the lower median of two
    e = c["estimate_10000_runs"]
    assert (e["workers"], e["waves"]) == (80, 125) and e["wall_s"] >= e["compute_s"] > 0
    assert "floor graph" in p.stdout and "campaign (2 runs" in p.stdout
    assert "full_system_over_floor_graph" not in r["ratios"]  # no full system in this run


def test_the_campaign_ratio_is_the_median_pair():
    from usvuav_sim.bench.stats import median_index

    assert median_index([1.5, 1.9, 1.7]) == 2
    assert median_index([None, 1.2, 3.0, 2.0]) == 3  # a failed pair left out; of 1.2, 2.0, 3.0 the middle
    assert median_index([1.8, 1.6]) == 1  # even count: the lower one
    assert median_index([None, None]) is None


def test_estimate_of_a_large_campaign():
    from usvuav_sim.bench.campaign import estimate

    e = estimate(30.0, 2.0)  # 2 s a run per core, 2 ms a task
    assert (e["workers"], e["run_s"], e["waves"], e["compute_s"], e["scheduler_busy_s"], e["wall_s"]) == (
        80,
        2.0,
        125,
        250.0,
        20.0,
        250.0,
    )
    assert estimate(30.0, 50.0)["wall_s"] == 500.0  # a scheduler slower than the results: it sets the pace
    assert estimate(30.0, 2.0, runs=10_001)["waves"] == 126

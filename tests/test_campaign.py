"""Campaigns (issue 8): a tiny grid x seeds run in parallel, resume, statistics, validation."""

import json
import math
import os
import statistics
import time
from pathlib import Path

import pytest
from conftest import free_domain_id, free_port, write_tiny_campaign

from usvuav_msgs_py.params import ConfigError
from usvuav_sim.analysis import table1 as T1
from usvuav_sim.campaign import engine, spec
from usvuav_sim.campaign import report as campaign_report
from usvuav_sim.campaign.dask_engine import dashboard_line, dask_client

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]


def test_tiny_campaign_runs_resumes_and_aggregates(tmp_path):
    camp = write_tiny_campaign(tmp_path)
    out = tmp_path / "out"
    t0 = time.monotonic()
    s1 = engine.run_campaign(camp, out=out, jobs=2, quiet=True)
    assert time.monotonic() - t0 < 120
    assert (s1["runs"], s1["executed"], s1["skipped"], s1["aborted"]) == (4, 4, 0, 0)
    rows = T1.read_results_csv(out / "results.csv")
    assert len(rows) == 4
    key = "quantizer_channel.tau_r.rho"
    assert sorted((float(r[key]), int(r["seed"])) for r in rows) == [(0.6, 1), (0.6, 2), (0.9, 1), (0.9, 2)]
    assert {r["scheme"] for r in rows} == {"proposed"}
    for r in rows:
        m = json.loads((out / r["name"] / "metrics.json").read_text())
        assert m["campaign"]["seed"] == int(r["seed"]) and m["campaign"]["grid"] == {key: float(r[key])}
        assert m["seed"] == int(r["seed"]) and m["scheme"] == "proposed" and not m["aborted"]
        assert m["steps"] == 150
        assert not (out / r["name"] / "bag").exists()  # bags off by default
        assert math.isfinite(float(r["mae_z_se_m"])) and int(r["transmissions_tau_r"]) >= 1
    assert (out / "campaign_report.md").is_file() and (out / "tradeoff.png").stat().st_size > 1000
    mtimes = {p: p.stat().st_mtime_ns for p in out.glob("*/metrics.json")}
    assert len(mtimes) == 4

    s2 = engine.run_campaign(camp, out=out, jobs=2, quiet=True)  # resume: everything is done
    assert (s2["executed"], s2["skipped"]) == (0, 4)
    assert {p: p.stat().st_mtime_ns for p in out.glob("*/metrics.json")} == mtimes
    scen = tmp_path / "tiny_scenario.yaml"  # a config edited since: its runs are stale and run again
    scen.write_text(scen.read_text().replace("max_steps: 150", "max_steps: 120"))
    s3 = engine.run_campaign(camp, out=out, jobs=2, quiet=True)
    assert (s3["executed"], s3["skipped"]) == (4, 0)
    assert {json.loads(p.read_text())["steps"] for p in out.glob("*/metrics.json")} == {120}

    agg = T1.aggregate(rows, [key])
    assert len(agg) == 2
    for a in agg:
        mine = [float(r["mae_z_se_m"]) for r in rows if r[key] == a[key]]
        assert a["n"] == 2
        assert a["stats"]["mae_z_se_m"][0] == pytest.approx(statistics.mean(mine))
        tx = [int(r["transmissions_tau_u"]) + int(r["transmissions_tau_r"]) for r in rows if r[key] == a[key]]
        assert a["stats"]["transmissions_total"][0] == pytest.approx(sum(tx) / 2)


def test_mean_ci_known_numbers():
    m, hw, n = T1.mean_ci([1.0, 2.0, 3.0, 4.0, 5.0])
    # mean 3, s = sqrt(2.5), t_{0.975,4} = 2.7764
    assert (m, n) == (3.0, 5)
    assert hw == pytest.approx(2.7764 * math.sqrt(2.5) / math.sqrt(5), rel=1e-4)
    m, hw, n = T1.mean_ci([2.0, 4.0])
    assert m == 3.0 and hw == pytest.approx(12.7062 * math.sqrt(2) / math.sqrt(2), rel=1e-4)
    assert math.isnan(T1.mean_ci([7.0])[1]) and T1.mean_ci([])[2] == 0
    assert T1.mean_ci([1.0, float("nan"), 3.0])[:1] == (2.0,)
    assert T1.t975(30) == pytest.approx(2.0423, abs=1e-3) and T1.t975(60) == pytest.approx(2.0003, abs=1e-3)


def test_pareto_front():
    pts = [(10, 5.0), (20, 3.0), (15, 6.0), (30, 1.0), (30, 2.0), (5, 9.0), (10, 5.0 + 1e-9), (float("nan"), 0.0)]
    # (15, 6) is dominated by (10, 5); (30, 2) by (30, 1); (10, 5+eps) by (10, 5)
    assert T1.pareto_front(pts) == [0, 1, 3, 5]
    assert T1.pareto_front([(1, 1), (1, 1)]) == [0, 1]  # equal points do not dominate each other


def test_unknown_grid_key_raises(tmp_path):
    with pytest.raises(ConfigError, match="quantizer_channel.tau_u.rhoo"):
        spec.load_campaign(write_tiny_campaign(tmp_path, "quantizer_channel.tau_u.rhoo"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: comparison\nseeds: [1]\ngrids: {}\n")
    with pytest.raises(ConfigError, match="grids"):
        spec.load_campaign(bad)
    bad.write_text("base: comparison\nseeds: []\n")
    with pytest.raises(ConfigError, match="seeds"):
        spec.load_campaign(bad)
    bad.write_text("base: comparison\nseeds: [1]\ngrid: {plant.env.waves.hs_m: [-1.0]}\n")
    with pytest.raises(ConfigError, match="hs_m"):
        spec.load_campaign(bad)


def test_shipped_campaigns_expand():
    for name, n in (
        ("rho_tradeoff", 120),
        ("sea_states", 120),
        ("adaptation_ablation", 40),
        ("tau_u_rho", 50),
        ("uav_attitude_front", 80),
        ("bad_link", 40),
    ):
        camp = spec.load_campaign(ROOT / "config" / "campaigns" / f"{name}.yaml")
        specs = spec.expand(camp)
        assert len(specs) == n and len({s["name"] for s in specs}) == n
        cfg = spec.config_of(camp, specs[-1])
        for k, v in specs[-1]["grid"].items():
            node, param = k.split(".", 1)
            assert cfg[node][param] == v


def _wait_for(pred, timeout: float, what: str) -> None:
    t_end = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > t_end:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.1)


def test_local_cluster_shows_its_dashboard_and_polls_slowly():
    """The line a campaign prints at its start names a dashboard that answers (bokeh is pinned), and
    every process of the cluster (scheduler, worker, its nanny) polls at the slowed intervals of
    config/dask/usvuav.yaml, without work stealing: the settings reached them."""
    import urllib.request

    from dask.utils import parse_timedelta

    from usvuav_sim.campaign.dask_engine import cluster_config

    settings = cluster_config()

    def ms(key):
        return 1000 * parse_timedelta(settings[key])

    def periods(dask_worker=None, dask_scheduler=None):
        server = dask_worker or dask_scheduler
        return {name: pc.callback_time for name, pc in server.periodic_callbacks.items()}

    with dask_client(1) as c:
        line = dashboard_line(c)
        assert line.startswith("campaign: dashboard http://127.0.0.1:"), line
        with urllib.request.urlopen(line.split()[-1], timeout=30) as page:
            assert page.status == 200
        scheduler = c.run_on_scheduler(periods)
        (worker,), (nanny,) = c.run(periods).values(), c.run(periods, nanny=True).values()
        stealing = c.run_on_scheduler(lambda dask_scheduler: "stealing" in dask_scheduler.extensions)
    tick, monitor = ms("distributed.admin.tick.interval"), ms("distributed.admin.system-monitor.interval")
    for p in (scheduler, worker, nanny):
        assert (p["tick"], p["monitor"]) == (tick, monitor), p
    for p in (worker, nanny):
        assert p["memory_monitor"] == ms("distributed.worker.memory.monitor-interval"), p
    assert not stealing


def test_campaign_on_a_dask_scheduler_survives_a_killed_worker(tmp_path):
    """The same campaign through a real `dask scheduler` and two `dask worker` processes on this
    host gives the local cluster's results.csv; a worker SIGKILLed mid-campaign loses no run and
    records none twice (its task runs again on the other worker)."""
    import signal
    import subprocess
    import sys

    camp = write_tiny_campaign(tmp_path)
    text = camp.read_text().replace("seeds: [1, 2]", "seeds: [1, 2, 3, 4]")
    camp.write_text(text)
    local = tmp_path / "local"
    engine.run_campaign(camp, out=local, jobs=2, quiet=True)
    port = free_port()
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    sched = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "distributed.cli.dask_scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--no-dashboard",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    workers = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_worker",
                f"tcp://127.0.0.1:{port}",
                "--nworkers",
                "1",
                "--nthreads",
                "1",
                "--no-dashboard",
                "--no-nanny",
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for _ in range(2)
    ]
    try:
        from distributed import Client

        with Client(f"tcp://127.0.0.1:{port}", timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
            assert dashboard_line(c) == "campaign: dashboard: none (the scheduler runs without one)"
        remote = tmp_path / "remote"
        done = []

        def run():
            done.append(engine.run_campaign(camp, out=remote, jobs=2, quiet=True, scheduler=f"tcp://127.0.0.1:{port}"))

        import threading

        th = threading.Thread(target=run)
        th.start()
        _wait_for(lambda: any(remote.glob("*/metrics.json")), 120, "the first run on the scheduler")
        killed = tmp_path / "killed"  # "<run> <worker address>", written by the worker it names

        def kill_if_running(dask_worker):  # look and kill in one step, in the worker: a run is in flight
            running = list(dask_worker.state.executing)
            if running:
                (ts,) = running  # (one thread: one run at a time)
                killed.write_text(f"{ts.run_spec.args[0][0]['run']} {dask_worker.address}")
                os.kill(os.getpid(), signal.SIGKILL)

        with Client(f"tcp://127.0.0.1:{port}", timeout=60) as c:
            addresses = list(c.scheduler_info()["workers"])

            def killed_one() -> bool:
                for a in addresses:
                    c.run(kill_if_running, workers=[a], on_error="return")
                    if killed.exists():
                        return True
                return False

            _wait_for(killed_one, 60, "a worker running a task")
        th.join(timeout=300)
        assert not th.is_alive() and done, "the campaign did not finish after a worker was killed"
        assert done[0]["executed"] == 8 and done[0]["aborted"] == 0
    finally:
        for p in [*workers, sched]:
            if p.poll() is None:
                p.kill()
            p.wait(timeout=30)
    rows_local = T1.read_results_csv(local / "results.csv")
    rows_remote = T1.read_results_csv(remote / "results.csv")
    assert len(rows_remote) == 8 and len({r["name"] for r in rows_remote}) == 8  # every run once
    assert rows_remote == rows_local  # the same numbers, wherever they ran
    run, victim = killed.read_text().split()
    ran_on = {f.parent.name: json.loads(f.read_text())["campaign"]["worker"] for f in remote.glob("*/metrics.json")}
    assert set(ran_on.values()) <= set(addresses), ran_on  # each run says where it ran
    assert ran_on[run] != victim, ran_on  # the run in flight at the kill ran again, on the other worker


def test_campaign_resumes_after_its_client_is_killed(tmp_path):
    """The client (and its local cluster) SIGKILLed mid-campaign: what was written stays, whole; the
    next call runs only the rest, and every run ends up recorded once."""
    import os
    import signal
    import subprocess
    import sys

    camp = write_tiny_campaign(tmp_path)
    camp.write_text(camp.read_text().replace("seeds: [1, 2]", "seeds: [1, 2, 3, 4]"))
    out = tmp_path / "out"
    p = subprocess.Popen(
        [sys.executable, "-m", "usvuav_sim.campaign", str(camp), "--out", str(out), "--jobs", "2", "--quiet"],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        _wait_for(lambda: len(list(out.glob("*/metrics.json"))) >= 2 or p.poll() is not None, 180, "two runs")
    finally:
        os.killpg(p.pid, signal.SIGKILL)  # the client and its cluster's processes at once
        p.wait(timeout=30)
    before = {f: f.stat().st_mtime_ns for f in out.glob("*/metrics.json")}
    assert 2 <= len(before) and all(json.loads(f.read_text())["steps"] == 150 for f in before)  # whole files
    s = engine.run_campaign(camp, out=out, jobs=2, quiet=True)
    assert s["runs"] == 8 and s["skipped"] == len(before) and s["executed"] == 8 - len(before) and s["aborted"] == 0
    assert {f: f.stat().st_mtime_ns for f in before} == before  # the runs done before were not run again
    rows = T1.read_results_csv(out / "results.csv")
    assert sorted((r["quantizer_channel.tau_r.rho"], r["seed"]) for r in rows) == sorted(
        (rho, str(seed)) for rho in ("0.6", "0.9") for seed in (1, 2, 3, 4)
    )


def test_the_client_writes_the_params_file_that_resume_compares(tmp_path):
    """``write_result`` writes the client's own params.yaml of the run, whatever text the worker had:
    ``is_done`` compares with that, so a worker host with another PyYAML cannot make a resumed
    campaign run everything again; a stale metrics.json goes first."""
    import copy

    from usvuav_msgs_py import params as P
    from usvuav_sim.campaign.dask_engine import write_result

    cfg = P.load_config("ship_short")
    run = tmp_path / "run"
    run.mkdir()
    (run / "metrics.json").write_text("{}")  # a run made before with other parameters
    write_result(
        run, {"metrics": {"aborted": False, "steps": 3}, "params_yaml": "worker's own text"}, P.params_text(cfg)
    )
    assert (run / "params.yaml").read_text() == P.params_text(cfg)
    assert json.loads((run / "metrics.json").read_text()) == {"aborted": False, "steps": 3}
    assert engine.is_done(run, cfg)
    edited = copy.deepcopy(cfg)
    edited["plant"]["max_steps"] = cfg["plant"]["max_steps"] + 1
    assert not engine.is_done(run, edited)


def test_run_on_writes_the_clients_params_text_not_the_workers(tmp_path, monkeypatch):
    """``run_on`` hands ``write_result`` the client's text of each task's configuration: a worker
    result carrying a params text of its own (another host's PyYAML) does not reach the run folder."""
    from distributed import Client

    from usvuav_msgs_py import params as P
    from usvuav_sim.campaign import dask_engine as D

    def fake_run_remote(task):  # what a worker with another YAML writer would send back
        return {
            "name": task[0]["run"],
            "status": "done",
            "metrics": {"aborted": False, "steps": 1},
            "params_yaml": "worker: text\n",
            "bag_tar": None,
            "wall_s": 0.0,
        }

    monkeypatch.setattr(D, "run_remote", fake_run_remote)
    cfgs = [P.load_config("ship_short"), P.load_config("ship_waypoints")]
    tasks = [({"run": f"r{i}"}, cfg, False, 60, 1) for i, cfg in enumerate(cfgs)]
    dirs = [tmp_path / f"r{i}" for i in range(2)]
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
        results = D.run_on(client, tasks, dirs, lambda r: None)
    assert sorted(r["name"] for r in results) == ["r0", "r1"]
    for d, cfg in zip(dirs, cfgs):
        assert json.loads((d / "metrics.json").read_text())["steps"] == 1  # (the fake worker ran)
        assert (d / "params.yaml").read_text() == P.params_text(cfg)
        assert engine.is_done(d, cfg)


def test_a_campaign_with_the_drone_reports_its_links(tmp_path):
    """The uav block's indexes go to results.csv, the aggregate and the report where the drone flies,
    and a campaign without it keeps the columns it always had."""
    import csv

    from usvuav_msgs_py import params as P

    camp = spec.load_campaign(ROOT / "config" / "campaigns" / "uav_attitude_front.yaml")
    every = spec.expand(camp)
    first = [s for s in every if s["grid"] == every[0]["grid"]][:3]
    specs = first + [next(s for s in every if s["grid"] != every[0]["grid"])]
    out = tmp_path / "camp"
    cfgs = [spec.config_of(camp, s) for s in specs]
    for i, (s, cfg) in enumerate(zip(specs, cfgs)):  # what a run leaves: metrics.json and its params.yaml
        d = out / s["name"]
        d.mkdir(parents=True)
        (d / "params.yaml").write_text(P.params_text(cfg))
        uav = {
            "mae_x_ae_m": 0.04 + 0.01 * i,
            "transmission_fraction_tau_phi": 0.16 + 0.01 * i,
            "saturated_steps": {"f_f": 0, "tau_phi": i, "tau_theta": 0, "tau_psi": 0},
        }
        (d / "metrics.json").write_text(json.dumps({"usv": {"mae_z_se_m": 5.0}, "uav": uav}))
    rows = engine.collect_rows(camp, specs, cfgs, out)
    assert [r["uav.transmission_fraction_tau_phi"] for r in rows] == [0.16, 0.17, 0.18, 0.19]
    assert [r["uav.saturated_steps.tau_phi"] for r in rows] == [0, 1, 2, 3]
    assert math.isnan(rows[0]["uav.mae_y_ae_m"])  # not in this metrics.json
    with open(T1.write_results_csv(rows, spec.grid_keys(camp), tmp_path / "results.csv"), newline="") as f:
        header = next(csv.reader(f))
    assert set(T1.UAV_INDICES) <= set(header) and header[-2:] == ["transmissions_total", "aborted"]
    agg = T1.aggregate(rows, spec.grid_keys(camp))
    # seeds 1..3 of the first grid point, then seed 1 of the second
    assert [a["n"] for a in agg] == [3, 1]
    assert agg[0]["stats"]["uav.mae_x_ae_m"][0] == pytest.approx(0.05)
    text = campaign_report.write_campaign_report(camp, rows, agg, tmp_path / "campaign_report.md").read_text()
    assert "### proposed: the drone" in text and "UAV tau_phi changes (fraction of steps)" in text
    # without the drone: the columns a campaign always had, and no drone table
    for r in rows:
        for k in T1.UAV_INDICES:
            r.pop(k)
    with open(T1.write_results_csv(rows, spec.grid_keys(camp), tmp_path / "ship.csv"), newline="") as f:
        assert next(csv.reader(f)) == [*T1.FIXED_COLUMNS, *spec.grid_keys(camp), *T1.INDICES, *T1.DERIVED, "aborted"]
    text = campaign_report.write_campaign_report(
        camp, rows, T1.aggregate(rows, spec.grid_keys(camp)), tmp_path / "ship_report.md"
    ).read_text()
    assert "the drone" not in text and "## proposed" in text


def test_a_figure_of_an_unknown_index_is_refused(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(
        "name: c\nbase: mission\nschemes: [proposed]\nseeds: [1]\n"
        "figure: {x: uav.transmission_fraction_tau_phi, y: uav.mae_w_m}\n"
    )
    with pytest.raises(ConfigError, match=r"'uav.mae_w_m' is not an index of results.csv"):
        spec.load_campaign(f)


def test_a_domain_held_by_one_process_is_not_claimed_by_another():
    """Every run takes its ROS domain through one per-host lock (``system.claim_domain``): a
    domain a run holds (here a child process that claimed it) is skipped by the next claim, and
    free again once that process is gone, however it ended."""
    import subprocess
    import sys

    from usvuav_sim.run.system import claim_domain, domain_free

    base = free_domain_id(150)
    child = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\nfrom usvuav_sim.run.system import claim_domain\n"
            f"print(claim_domain({base}), flush=True)\ntime.sleep(60)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        held = int(child.stdout.readline())
        assert held == base and not domain_free(held)
        mine = claim_domain(held)
        assert mine != held and not domain_free(mine)
    finally:
        child.kill()
        child.wait(timeout=30)
    assert domain_free(held)  # SIGKILLed: its lock went with it


def test_a_list_valued_grid_point_is_aggregated():
    """A grid value that is a list (an outage window, envelope_outage.yaml) groups the runs like any
    other value, and the aggregate keeps the list."""
    from usvuav_sim.analysis.table1 import aggregate

    rows = [
        {"scheme": "proposed", "seed": s, "q.outage_end_s": [450.0 + w], "mae_z_se_m": str(5.0 + w + s)}
        for w in (5.0, 10.0)
        for s in (1, 2)
    ]
    agg = aggregate(rows, ["q.outage_end_s"])
    assert [a["q.outage_end_s"] for a in agg] == [[455.0], [460.0]] and [a["n"] for a in agg] == [2, 2]
    assert agg[1]["stats"]["mae_z_se_m"][0] == pytest.approx(16.5)

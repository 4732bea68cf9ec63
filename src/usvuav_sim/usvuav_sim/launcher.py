"""`usvuav-run` (behind scripts/run.sh): start every node as its own process, show
progress, stop them all at the end or on Ctrl-C, write the bag and metrics.json.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

import numpy as np

from usvuav_msgs_py.params import (ConfigError, load_config, scenario_meta, scenario_name, scheme_file, scheme_of,
                                   write_params_file)

from . import bagio
from .metrics import (UAV_CHANNELS, USV_CHANNELS, adaptation_block, phase_start_times, saturated_steps,
                      uav_metrics, usv_metrics)

# (node name, module): the recorder first so it is listening before anything is published
NODES = [
    ("recorder", "usvuav_sim.recorder_node"),
    ("guidance", "usvuav_guidance.guidance_node"),
    ("usv_controller", "usvuav_control.usv_controller_node"),
    ("uav_controller", "usvuav_control.uav_controller_node"),
    ("quantizer_channel", "usvuav_control.quantizer_channel_node"),
    ("plant", "usvuav_sim.plant_node"),
]


def nodes_for(cfg: dict) -> list:
    """The nodes a configuration needs (the UAV controller only with the UAV)."""
    return [(n, m) for n, m in NODES if n != "uav_controller" or cfg["plant"]["uav_enabled"]]


def parse_args(argv=None):
    ap = argparse.ArgumentParser(prog="run.sh", description="Run a usvuav scenario: five ROS 2 nodes, one bag.")
    ap.add_argument("--scenario", default="mission", help="scenario name in config/scenarios or a YAML file")
    ap.add_argument("--out", type=Path, help="run folder (default runs/<scenario>-<time>)")
    ap.add_argument("--seed", type=int, help="seed of the run's random generator (overrides the scenario)")
    ap.add_argument("--quiet", action="store_true", help="no progress line")
    ap.add_argument("--realtime", action="store_true", help="pace sim time to the wall clock (default: lock-step, "
                    "as fast as the nodes allow)")
    ap.add_argument("--rate", type=float, default=1.0, help="with --realtime: sim seconds per wall second")
    ap.add_argument("--namespace", default="", help="put the whole system under this ROS namespace")
    ap.add_argument("--single-process", action="store_true", help="all nodes in this one process on one executor "
                    "(same topics, same lock-step, same metrics; for fast experiments)")
    ap.add_argument("--respawn", action="store_true", help="restart a node that dies (guidance, controllers, link) "
                    "instead of stopping the run")
    ap.add_argument("--campaign", type=Path, help="a seeds campaign folder (e.g. runs/campaigns/table1_seeds): "
                    "its mean ± 95 %% half-width beside Table 1 of the run's report")
    args = ap.parse_args(argv)
    if args.campaign is not None and not (args.campaign / "results.csv").is_file():
        ap.error(f"--campaign {args.campaign}: no results.csv there (run ./scripts/campaign.sh "
                 "config/campaigns/table1_seeds.yaml first)")
    if args.rate <= 0 or not math.isfinite(args.rate):
        ap.error("--rate must be a finite number > 0")
    if args.namespace and not args.namespace.startswith("/"):
        args.namespace = "/" + args.namespace
    return args


def ros_env() -> dict:
    env = dict(os.environ)
    if "ROS_DOMAIN_ID" not in env:
        env["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 200)  # one domain per run
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


class Progress:
    """Follows the plant's periodic /diagnostics (step, path progress) from its own ROS
    node: off the loop's critical path, one message per plant diagnostics period."""

    def __init__(self, env_domain: int, namespace: str = ""):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from usvuav_msgs_py import qos, topics
        from usvuav_msgs_py.runtime import make_executor

        self.rclpy = rclpy
        self.ctx = rclpy.context.Context()
        rclpy.init(context=self.ctx, domain_id=env_domain, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node("run_progress", context=self.ctx, namespace=namespace or None)
        self.t = 0.0
        self.progress = 0.0
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._cb, qos.VIEWER, raw=True)
        self.executor = make_executor(self.ctx)
        self.executor.add_node(self.node)

    def _cb(self, data: bytes) -> None:
        from usvuav_msgs_py import cdr

        t_ns, statuses = cdr.decode_statuses(data)
        for name, values in statuses:
            if name == "plant" and "progress" in values:
                self.t = t_ns / cdr.NS_PER_S
                self.progress = float(values["progress"])

    def spin(self, timeout: float) -> None:
        self.executor.spin_once(timeout_sec=timeout)

    def close(self) -> None:
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.ctx)


def _stop(procs: dict, names, sig, timeout: float) -> None:
    for n in names:
        p = procs.get(n)
        if p is not None and p.poll() is None:
            p.send_signal(sig)
    deadline = time.monotonic() + timeout
    for n in names:
        p = procs.get(n)
        if p is None:
            continue
        try:
            p.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def align_by_stamp(*series):
    """Rows of each (stamps, array) series at the stamps all of them have, in the first's order."""
    index = [dict(zip(t.tolist(), range(len(t)))) for t, _ in series[1:]]
    t0 = series[0][0].tolist()
    keep = [i for i, t in enumerate(t0) if all(t in ix for ix in index)]
    out = [series[0][1][keep]]
    for (_, a), ix in zip(series[1:], index):
        out.append(a[[ix[t0[i]] for i in keep]].reshape(len(keep), *a.shape[1:]))
    return out


def compute_metrics(run_dir: Path, cfg: dict) -> dict:
    """metrics.json content from the run's bag."""
    from usvuav_msgs_py import topics as T

    data = bagio.read_bag(run_dir / "bag", decoded=True)
    ns = cfg.get("_namespace", "")
    data = {k[len(ns):] if ns and k.startswith(ns + "/") else k: v for k, v in data.items()}
    if T.resolve(T.USV_POSE) not in data:
        return {"steps": 0, "sim_time_s": 0.0}
    t_pose, ship = bagio.poses(data[T.resolve(T.USV_POSE)])
    t_tw, twist = bagio.twists(data.get(T.resolve(T.USV_TWIST), []))
    t_ref, lvs = bagio.poses(data.get(T.resolve(T.USV_REF_POSE), []))
    t_cmd, cmd = bagio.wrenches(data.get(T.resolve(T.USV_CMD), []))
    t_raw, raw = bagio.wrenches(data.get(T.resolve(T.USV_CMD_RAW), []))
    # align on the steps that have the ship state, its reference and the delivered and raw commands
    t_k, ship_k, tw_k, lvs_k, cmd_k, raw_k = align_by_stamp(
        (t_pose, t_pose), (t_pose, ship), (t_tw, twist), (t_ref, lvs), (t_cmd, cmd), (t_raw, raw))
    plant_diag = bagio.diagnostics(data.get(T.resolve(T.DIAGNOSTICS), []), "plant")
    status = bagio.diagnostics(data.get(T.resolve(T.GUIDANCE_STATUS), []), "guidance")
    last_plant = plant_diag[-1][1] if plant_diag else {}
    finished = any(v.get("finished") == "True" for t, v in status if t <= (t_pose[-1] if len(t_pose) else 0))
    g, c = cfg["guidance"], cfg["usv_controller"]
    end = (g["usv.waypoints_x"][-1], g["usv.waypoints_y"][-1]) if g["usv.mode"] == "waypoints" else \
        tuple(lvs[-1, :2]) if len(lvs) else (math.nan, math.nan)
    usv = usv_metrics(ship_k, lvs_k, cmd_k, end, cfg["plant"]["usv.completion_radius_m"], finished,
                      int(last_plant.get("lost_commands", 0)), t=t_k / 1e9, t_settle=cfg["plant"]["t_settle_s"],
                      raw=raw_k, limits=(c["tau_u_max"], c["tau_r_max"]), surge=tw_k[:, 0])
    diag = data.get(T.resolve(T.DIAGNOSTICS), [])
    usv["adaptation"] = controller_adaptation(diag, "usv_controller", USV_CHANNELS)
    link = bagio.diagnostics(diag, "quantizer_channel")
    last_link = link[-1][1] if link else {}
    usv["link"] = link_block(last_link, USV_CHANNELS, cfg["quantizer_channel"], "usv")
    out = {"steps": len(t_pose), "sim_time_s": float(t_pose[-1]) / 1e9 if len(t_pose) else 0.0, "usv": usv,
           "rejected_messages": hygiene_block(diag)}
    if last_plant.get("stalled"):  # the plant's stall watchdog stopped the run (exit code 5)
        out.update(aborted=True, reason=f"stalled: {last_plant['stalled']}")
    if cfg["plant"]["uav_enabled"] and T.resolve(T.UAV_POSE) in data:
        out["uav"] = _uav_block(data, cfg, ship_k, status)
    return out


def controller_adaptation(diag_msgs, node: str, channels) -> dict:
    """metrics.json's ``adaptation`` block of a controller from its estimates on /diagnostics
    (``<channel>.<estimate>`` values, ``.at_bound`` and ``samples`` counts; see
    ``usvuav_control.fuzzy_dsc.adaptation_values``)."""
    from usvuav_control.fuzzy_dsc import ESTIMATES

    series = [v for _, v in bagio.diagnostics(diag_msgs, node) if "samples" in v]
    if not series:
        return {}
    last = series[-1]
    steps = int(float(last["samples"]))
    samples = {ch: {n: ([float(v[f"{ch}.{n}"]) for v in series], int(float(last[f"{ch}.{n}.at_bound"])))
                    for n in ESTIMATES} for ch in channels}
    return adaptation_block(samples, steps)


def hygiene_block(diag_msgs) -> dict:
    """Messages each node dropped (non-finite, stale or far-future stamp, wrong frame), from the
    last counts it published on /diagnostics."""
    from usvuav_msgs_py.hygiene import Hygiene

    out = {}
    for node in ("plant", "guidance", "usv_controller", "uav_controller", "quantizer_channel"):
        d = bagio.diagnostics(diag_msgs, node)
        if d:
            out[node] = {k: int(d[-1][1].get(k, 0)) for k in Hygiene.KINDS}
    return out


def link_block(diag: dict, channels, qcfg: dict, vehicle: str) -> dict:
    """Per channel: commands delivered, dropped and late through the link, from its last
    statistics on /diagnostics; plus the outage windows configured."""
    out = {ch: {k: int(diag.get(f"{k}_{ch}", 0)) for k in ("delivered", "dropped", "late", "outage_steps")}
           for ch in channels}
    out["outages_s"] = [list(w) for w in zip(qcfg[f"{vehicle}.faults.outage_start_s"],
                                             qcfg[f"{vehicle}.faults.outage_end_s"])]
    out["loss_probability"] = qcfg[f"{vehicle}.faults.loss_probability"]
    return out


def _uav_block(data: dict, cfg: dict, ship_k: np.ndarray, status) -> dict:
    from usvuav_control.uav_controller import CHANNELS as UAV_LOOPS
    from usvuav_control.uav_controller_node import LvaReference, heading_reference
    from usvuav_msgs_py import topics as T

    t_a, uav = bagio.poses3d(data[T.resolve(T.UAV_POSE)])
    t_l, lva = bagio.poses3d(data.get(T.resolve(T.UAV_REF_POSE), []))
    t_c, cmd = bagio.uav_wrenches(data.get(T.resolve(T.UAV_CMD), []))
    t_r, raw = bagio.uav_wrenches(data.get(T.resolve(T.UAV_CMD_RAW), []))
    uav_k, lva_k, cmd_k, raw_k = align_by_stamp((t_a, uav), (t_l, lva), (t_c, cmd), (t_r, raw))
    lva_k = lva_k[:, [0, 1, 2, 5]]
    los = cfg["uav_controller"]["psi_los_distance_m"]
    psi_ref = np.array([heading_reference(LvaReference(l[0], l[1], l[2], 0, 0, 0, l[3], 0), a[0], a[1], los)
                        for a, l in zip(uav_k, lva_k)])
    phase_times = phase_start_times([(t / 1e9, v["phase"]) for t, v in status if "phase" in v])
    out = uav_metrics(uav_k, lva_k, psi_ref, cmd_k, ship_k[-1, :2] if len(ship_k) else (math.nan, math.nan),
                      phase_times)
    link = bagio.diagnostics(data.get(T.resolve(T.DIAGNOSTICS), []), "quantizer_channel")
    out["link"] = link_block(link[-1][1] if link else {}, UAV_CHANNELS, cfg["quantizer_channel"], "uav")
    c = cfg["uav_controller"]
    out["saturated_steps"] = {"f_f": int(np.count_nonzero((raw_k[:, 0] >= c["F_max"] * (1 - 1e-12))
                                                          | (raw_k[:, 0] <= c["F_min"]))),
                              **{ch: saturated_steps(raw_k[:, i], c["tau_max"])
                                 for i, ch in enumerate(UAV_CHANNELS[1:], start=1)}}
    out["adaptation"] = controller_adaptation(data.get(T.resolve(T.DIAGNOSTICS), []), "uav_controller",
                                              UAV_LOOPS)
    return out


def clean_shared_memory() -> None:
    """Remove Fast DDS shared-memory files left by killed runs (`fastdds shm clean` removes
    only segments whose owner is gone, so a run beside this one is not disturbed)."""
    tool = Path(sys.executable).parent / "fastdds"
    if tool.exists():
        try:
            subprocess.run([str(tool), "shm", "clean"], capture_output=True, timeout=30)
        except (OSError, subprocess.TimeoutExpired):
            pass


def run(args) -> int:
    """One run, or one run per scheme when the scenario lists schemes (Section 5.2)."""
    clean_shared_memory()
    overrides = {"/**": {"seed": args.seed}} if args.seed is not None else {}
    if args.realtime:
        overrides["plant"] = {"realtime_rate": args.rate}
    try:
        meta = scenario_meta(args.scenario)
        schemes = list(meta.get("schemes", []))
        variants = [(sch, load_config(args.scenario, overrides, [scheme_file(sch)])) for sch in schemes] or \
            [(None, load_config(args.scenario, overrides))]
    except ConfigError as e:
        print(f"run.sh: configuration error: {e}", file=sys.stderr)
        return 2
    name = scenario_name(args.scenario)
    top = args.out or Path("runs") / f"{name}-{datetime.now().strftime('%Y%m%d-%H%M%S')}"
    dirs = [top / sch if sch else top for sch, _ in variants]
    for d in dirs:
        if (d / "bag").exists():
            print(f"run.sh: {d}/bag already exists: choose another --out", file=sys.stderr)
            return 2
    code = 0
    for (sch, cfg), d in zip(variants, dirs):
        if sch:
            print(f"run.sh: scheme {sch} ({schemes.index(sch) + 1}/{len(schemes)})", file=sys.stderr)
        m = run_one(args, cfg, name, d)
        code = max(code, 0 if not m["aborted"] else 1)
        if m["aborted"] and m["reason"].startswith("interrupted"):
            break
    try:
        from .report import write_report

        done = [d for d in dirs if (d / "metrics.json").is_file()]
        try:
            report = write_report(done, top / "report", campaign=args.campaign)
        except ValueError as e:  # the campaign does not fit these runs: the report without its intervals
            if args.campaign is None:
                raise
            print(f"run.sh: no intervals from {args.campaign}: {e}", file=sys.stderr)
            report = write_report(done, top / "report")
            code = max(code, 1)
        print(f"run.sh: report {report}", file=sys.stderr)
    except Exception as e:  # the runs stand without their report; say why
        print(f"run.sh: report not written: {e}", file=sys.stderr)
        code = max(code, 1)
    return code


def run_one(args, cfg: dict, name: str, run_dir: Path) -> dict:
    """Start the nodes of one configuration, supervise them, write the bag and metrics.json."""
    if getattr(args, "single_process", False):
        return run_one_in_process(args, cfg, name, run_dir)
    (run_dir / "logs").mkdir(parents=True, exist_ok=True)
    cfg["recorder"]["bag_path"] = str((run_dir / "bag").resolve())
    nodes = nodes_for(cfg)
    cfg["plant"]["wait_for_nodes"] = [n for n, _ in nodes if n != "plant"]
    params = run_dir / "params.yaml"
    write_params_file(cfg, params, args.namespace)
    env = ros_env()
    print(f"run.sh: scenario {name}, seed {cfg['plant']['seed']}, ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}, "
          f"output {run_dir}", file=sys.stderr)

    interrupted = {"sig": None}

    def on_signal(signum, frame):
        interrupted["sig"] = signum

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    procs: dict = {}
    logs = {}
    cmds = {}
    respawns = []
    t0 = time.monotonic()
    reason = None
    progress = None
    try:
        for n, module in nodes:
            logs[n] = open(run_dir / "logs" / f"{n}.log", "w")
            cmd = [sys.executable, "-m", module, "--ros-args", "--params-file", str(params)]
            if args.namespace:
                cmd += ["-r", f"__ns:={args.namespace}"]
            cmds[n] = cmd
            procs[n] = subprocess.Popen(cmd, env=env, stdout=logs[n], stderr=subprocess.STDOUT)
        progress = Progress(int(env["ROS_DOMAIN_ID"]), args.namespace)
        tty = sys.stderr.isatty() and not args.quiet
        last_print = 0.0
        last_decile = -1
        while True:
            progress.spin(0.1)
            if interrupted["sig"] is not None:
                reason = f"interrupted by signal {signal.Signals(interrupted['sig']).name}"
                break
            rc = procs["plant"].poll()
            if rc is not None:
                if rc != 0:
                    reason = f"plant exited with code {rc}"
                break
            dead = [(n, p.returncode) for n, p in procs.items() if n != "plant" and p.poll() is not None]
            if dead:
                n, rc = dead[0]
                if args.respawn and n != "recorder":
                    print(f"\nrun.sh: node {n} died with exit code {rc}: respawning it", file=sys.stderr)
                    logs[n].write(f"\n--- run.sh: died with exit code {rc}, respawned ---\n")
                    logs[n].flush()
                    procs[n] = subprocess.Popen(cmds[n], env=env, stdout=logs[n], stderr=subprocess.STDOUT)
                    respawns.append({"node": n, "exit_code": rc, "wall_s": round(time.monotonic() - t0, 3)})
                    continue
                reason = f"node {n} died with exit code {rc}"
                print(f"\nrun.sh: {reason}", file=sys.stderr)
                break
            now = time.monotonic()
            if not args.quiet and now - last_print > 0.5:
                last_print = now
                line = f"sim t = {progress.t:7.1f} s | path {100 * progress.progress:5.1f} % | wall {now - t0:6.1f} s"
                if tty:
                    print("\r" + line, end="", file=sys.stderr, flush=True)
                elif int(10 * progress.progress) > last_decile:
                    last_decile = int(10 * progress.progress)
                    print(line, file=sys.stderr, flush=True)
    finally:
        # the end of a run or Ctrl-C: SIGINT, each node waits (bounded) until the recorder has
        # acknowledged what it sent; aborted because a node died (or one was respawned: its
        # dead incarnation stays matched): SIGTERM, stop now
        dead = bool(respawns) or (reason is not None and " died " in reason)
        _stop(procs, [n for n, _ in nodes if n != "recorder"], signal.SIGTERM if dead else signal.SIGINT,
              5.0 if dead else 40.0)
        _stop(procs, ["recorder"], signal.SIGINT, 20.0)
        if progress is not None:
            progress.close()
        for f in logs.values():
            f.close()
        for s, h in old.items():
            signal.signal(s, h)
    wall = time.monotonic() - t0
    if sys.stderr.isatty() and not args.quiet:
        print(file=sys.stderr)
    if procs.get("recorder") is not None and procs["recorder"].returncode not in (0, None):
        reason = reason or f"recorder exited with code {procs['recorder'].returncode}"
    if reason:
        for n in procs:
            tail = (run_dir / "logs" / f"{n}.log").read_text().strip().splitlines()[-5:]
            if any("ERROR" in line or "Traceback" in line for line in tail):
                print(f"--- {n} log (last lines) ---\n" + "\n".join(tail), file=sys.stderr)
    metrics = {"scenario": name, "scheme": scheme_of(cfg), "seed": cfg["plant"]["seed"], "namespace": args.namespace,
               "realtime_rate": cfg["plant"]["realtime_rate"], "respawns": respawns, "aborted": reason is not None,
               "reason": reason or "", "wall_time_s": wall}
    cfg["_namespace"] = args.namespace
    try:
        metrics.update(compute_metrics(run_dir, cfg))
    except Exception as e:  # a bag that cannot be read is itself a result to report
        metrics["aborted"] = True
        metrics["reason"] = (reason + "; " if reason else "") + f"bag unreadable: {e}"
    (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=2, default=_json_default) + "\n")
    print_summary(metrics, run_dir)
    return metrics


def run_one_in_process(args, cfg: dict, name: str, run_dir: Path) -> dict:
    """The --single-process mode: every node in this process (single_process.py)."""
    from .single_process import run_single_process

    run_dir.mkdir(parents=True, exist_ok=True)
    write_params_file(cfg, run_dir / "params.yaml", args.namespace)
    res = run_single_process(cfg, run_dir, quiet=args.quiet, namespace=args.namespace)
    metrics = {"scenario": name, "scheme": scheme_of(cfg), "seed": cfg["plant"]["seed"], "namespace": args.namespace,
               "realtime_rate": cfg["plant"]["realtime_rate"], "mode": "single_process", "respawns": [],
               "aborted": bool(res["aborted"]), "reason": res.get("reason", ""), "wall_time_s": res["wall_time_s"]}
    cfg = dict(cfg, _namespace=args.namespace)
    try:
        metrics.update(compute_metrics(run_dir, cfg))
    except Exception as e:
        metrics["aborted"] = True
        metrics["reason"] = (metrics["reason"] + "; " if metrics["reason"] else "") + f"bag unreadable: {e}"
    (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=2, default=_json_default) + "\n")
    print_summary(metrics, run_dir)
    return metrics


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(type(o))


def print_summary(m: dict, run_dir: Path) -> None:
    u = m.get("usv", {})
    print(f"run.sh: {'ABORTED: ' + m['reason'] if m['aborted'] else 'done'}: {m.get('steps', 0)} steps, "
          f"{m.get('sim_time_s', 0):.1f} s sim in {m['wall_time_s']:.1f} s wall", file=sys.stderr)
    a = m.get("uav", {})
    if a:
        print(f"  UAV: MAE x_ae {a['mae_x_ae_m']:.3f} m, y_ae {a['mae_y_ae_m']:.3f} m, z_ae {a['mae_z_ae_m']:.3f} m, "
              f"psi_ae {a['mae_psi_ae_deg']:.2f} deg, max tilt {a['max_tilt_deg']:.1f} deg, "
              f"rendezvous distance {a['rendezvous_distance_m']:.2f} m, phases "
              + ", ".join(f"{k} {v:.1f} s" for k, v in a["phase_times_s"].items()), file=sys.stderr)
    if u:
        print(f"  USV: path_completed {u['path_completed']}, MAE z_se {u['mae_z_se_m']:.3f} m, "
              f"MAE psi_e {u['mae_psi_e_deg']:.3f} deg, MCI tau_u {u['mci_tau_u']:.4g} N, tau_r {u['mci_tau_r']:.4g} N m, "
              f"transmissions tau_u {u['transmissions_tau_u']} ({100 * u['transmission_fraction_tau_u']:.1f} %), "
              f"tau_r {u['transmissions_tau_r']} ({100 * u['transmission_fraction_tau_r']:.1f} %), "
              f"lost {u['lost_commands']}", file=sys.stderr)
    print(f"  bag: {run_dir / 'bag'}\n  metrics: {run_dir / 'metrics.json'}", file=sys.stderr)


def main(argv=None) -> None:
    sys.exit(run(parse_args(argv)))


if __name__ == "__main__":
    main()

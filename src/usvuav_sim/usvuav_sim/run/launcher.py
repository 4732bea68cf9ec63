"""`usvuav-run` (behind scripts/run.sh): start every node as its own process, show
progress, stop them all at the end or on Ctrl-C, write the bag and metrics.json.
"""

from __future__ import annotations

import argparse
import math
import signal
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

from usvuav_msgs_py.params import ConfigError, scenario_meta, scenario_name, write_params_file
from usvuav_msgs_py.schemes import load_scheme
from usvuav_sim.analysis.runs import finish_metrics, run_fields
from usvuav_sim.run.interrupts import Interrupts, SkipReport
from usvuav_sim.run.node_list import nodes_for
from usvuav_sim.run.system import ProgressLine, load_system_config, print_summary, ros_env
from usvuav_sim.viz.bridge import add_viz_arguments, check_viz_address, open_wide_warning, viewer_url


def parse_args(argv=None):
    ap = argparse.ArgumentParser(prog="run.sh", description="Run a usvuav scenario: five ROS 2 nodes, one bag.")
    ap.add_argument("--scenario", default="mission", help="scenario name in config/scenarios or a YAML file")
    ap.add_argument("--out", type=Path, help="run folder (default runs/<scenario>-<time>)")
    ap.add_argument("--seed", type=int, help="seed of the run's random generator (overrides the scenario)")
    ap.add_argument("--quiet", action="store_true", help="no progress line")
    ap.add_argument(
        "--realtime",
        action="store_true",
        help="pace sim time to the wall clock (default: lock-step, as fast as the nodes allow)",
    )
    ap.add_argument(
        "--free-run",
        action="store_true",
        help="off the lock-step: the plant runs at --rate x wall time and never waits, the other nodes act "
        "on ticks of the control period in its clock (docs/free-run.md)",
    )
    ap.add_argument(
        "--external-plant",
        action="store_true",
        help="the free run against a vehicle or simulator of your own: every node but the plant; the vehicle "
        "publishes /clock and the states and takes the commands (the scenario's remappings rename them; "
        "docs/free-run.md)",
    )
    ap.add_argument(
        "--rate", type=float, default=1.0, help="with --realtime or --free-run: sim seconds per wall second"
    )
    ap.add_argument("--namespace", default="", help="put the whole system under this ROS namespace")
    ap.add_argument(
        "--single-process",
        action="store_true",
        help="all nodes in this one process on one executor "
        "(same topics, same lock-step, same metrics; for fast experiments)",
    )
    ap.add_argument(
        "--respawn",
        action="store_true",
        help="restart a node that dies (guidance, controllers, link) instead of stopping the run",
    )
    ap.add_argument(
        "--schemes",
        help="comma-separated schemes to run the scenario under, one run each (names "
        "from config/schemes/ or an installed package, or scheme files), instead of the scenario's own",
    )
    ap.add_argument(
        "--check",
        action="store_true",
        help="validate the scenario (every check a node would make at its "
        "start) and exit without starting anything: 0 valid, 2 not",
    )
    ap.add_argument(
        "--campaign",
        type=Path,
        help="a seeds campaign folder (e.g. runs/campaigns/table1_seeds): "
        "its mean ± 95 %% half-width beside Table 1 of the run's report",
    )
    ap.add_argument(
        "--no-report",
        action="store_true",
        help="the bag and metrics.json only, no report (a script that reads the metrics; "
        "`usvuav-report DIR` writes it later, `usvuav-report DIR/* --out DIR/report` for --schemes)",
    )
    add_viz_arguments(ap)
    args = ap.parse_args(argv)
    if args.no_report and args.campaign is not None:
        ap.error("--campaign puts its intervals in the report: not with --no-report")
    if args.campaign is not None and not (args.campaign / "results.csv").is_file():
        ap.error(
            f"--campaign {args.campaign}: no results.csv there (run ./scripts/campaign.sh "
            "config/campaigns/table1_seeds.yaml first)"
        )
    if args.rate <= 0 or not math.isfinite(args.rate):
        ap.error("--rate must be a finite number > 0")
    if args.external_plant:
        args.free_run = True
    if args.free_run and (args.realtime or args.single_process):
        ap.error(
            "--free-run runs every node in its own process at its own pace: not with "
            + ("--realtime (the lock-step paced)" if args.realtime else "--single-process (one executor)")
        )
    if args.namespace and not args.namespace.startswith("/"):
        args.namespace = "/" + args.namespace
    return args


class Progress:
    """Follows the plant's periodic /diagnostics (step, path progress) from its own ROS
    node: off the loop's critical path, one message per plant diagnostics period."""

    def __init__(self, env_domain: int, namespace: str = "", external: bool = False):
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
        self.finished = False  # (an external vehicle's run: the guidance says when the path is done)
        self.started = False  # (an external run: the guidance has taken a step of the vehicle's clock)
        self.step = 0  # the guidance's newest step
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._cb, qos.VIEWER, raw=True)
        if external:  # (no plant: the guidance's status says where the run is; at 10 Hz of sim time, so
            # not in a lock-step run, where it would cost the launcher CPU the nodes need)
            self.node.create_subscription(DiagnosticArray, topics.GUIDANCE_STATUS, self._status, qos.VIEWER, raw=True)
        self.executor = make_executor(self.ctx)
        self.executor.add_node(self.node)

    def _cb(self, data: bytes) -> None:
        from usvuav_msgs_py import cdr

        t_ns, statuses = cdr.decode_statuses(data)
        for name, values in statuses:
            if name == "plant" and "progress" in values:
                self.t = t_ns / cdr.NS_PER_S
                self.progress = float(values["progress"])

    def _status(self, data: bytes) -> None:
        from usvuav_msgs_py import cdr

        t_ns, _, values = cdr.decode_diagnostics(data)
        if "step" in values:  # (the free run's guidance: its step, from the vehicle's first stamp)
            self.step = max(self.step, int(float(values["step"])))
            if self.step > 0:
                self.started = True
        if values.get("finished") == "True":
            self.finished = True
        if "progress" in values and t_ns / cdr.NS_PER_S > self.t:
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


def clean_shared_memory() -> None:
    """Remove Fast DDS shared-memory files left by killed runs (`fastdds shm clean` removes
    only segments whose owner is gone, so a run beside this one is not disturbed)."""
    tool = Path(sys.executable).parent / "fastdds"
    if tool.exists():
        try:
            subprocess.run([str(tool), "shm", "clean"], capture_output=True, timeout=30)
        except (OSError, subprocess.TimeoutExpired):
            pass


def load_variants(args, overrides: dict) -> tuple[list, list]:
    """(scheme names, [(scheme or None, validated config)]): one configuration per scheme the run asks
    for (``--schemes``, else the scenario's), each validated and its parts built; ConfigError else."""
    meta = scenario_meta(args.scenario)
    schemes = (
        [s.strip() for s in args.schemes.split(",") if s.strip()] if args.schemes else list(meta.get("schemes", []))
    )
    loaded = [load_scheme(sch) for sch in schemes]
    schemes = [sch.name for sch in loaded]
    twice = sorted({n for n in schemes if schemes.count(n) > 1})
    if twice:
        raise ConfigError(
            f"--schemes: {', '.join(twice)} more than once: each scheme once (a scheme's name is its file's stem)"
        )
    from usvuav_sim.analysis.figures import check_scheme_colors

    try:
        check_scheme_colors(schemes)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    variants = [(sch.name, load_system_config(args.scenario, overrides, [sch.path])) for sch in loaded] or [
        (None, load_system_config(args.scenario, overrides))
    ]
    return schemes, variants


def run(args) -> int:
    """One run, or one run per scheme when the scenario lists schemes (Section 5.2)."""
    clean_shared_memory()
    overrides = {"/**": {"seed": args.seed}} if args.seed is not None else {}
    if args.realtime or args.free_run:
        overrides["plant"] = {"realtime_rate": args.rate}
    if args.free_run:
        overrides["/**"] = dict(overrides.get("/**", {}), free_run=True)
    if args.viz:
        try:
            args.viz_port = check_viz_address(args.viz_host, args.viz_port)
        except ValueError as e:
            print(f"run.sh: {e}", file=sys.stderr)
            return 2
        overrides["foxglove_bridge"] = {"enabled": True, "host": args.viz_host, "port": args.viz_port}
    else:  # (only --viz starts the bridge: a scenario cannot, past the port check and the warning)
        overrides["foxglove_bridge"] = {"enabled": False}
    try:
        schemes, variants = load_variants(args, overrides)
    except ConfigError as e:
        print(f"run.sh: configuration error: {e}", file=sys.stderr)
        return 2
    if args.check:
        print(
            f"run.sh: {args.scenario}: valid, nothing started ({len(variants)} run(s)"
            + (f": {', '.join(schemes)}" if schemes else "")
            + ")",
            file=sys.stderr,
        )
        return 0
    name = scenario_name(args.scenario)
    args.remappings = scenario_meta(args.scenario).get("remappings", [])
    if args.remappings and args.single_process:
        print(
            "run.sh: the scenario's remappings rename the topics between processes: not with --single-process",
            file=sys.stderr,
        )
        return 2
    if args.viz:
        warning = open_wide_warning(args.viz_host)
        if warning:
            print(f"run.sh: {warning}", file=sys.stderr)
        print(
            f"run.sh: watch live in Foxglove: open connection {viewer_url(args.viz_host, args.viz_port)} "
            "(layout: config/foxglove/usvuav.json)"
            + ("" if args.realtime or args.free_run else "; --realtime paces the run to the wall clock"),
            file=sys.stderr,
        )
    top = args.out or Path("runs") / f"{name}-{datetime.now().strftime('%Y%m%d-%H%M%S')}"
    dirs = [top / sch if sch else top for sch, _ in variants]
    for d in dirs:
        if (d / "bag").exists():
            print(f"run.sh: {d}/bag already exists: choose another --out", file=sys.stderr)
            return 2
    interrupts = Interrupts(report=not args.no_report).install()
    try:
        return _run_variants(args, name, schemes, variants, dirs, top, interrupts)
    finally:
        interrupts.restore()


def _run_variants(args, name: str, schemes, variants, dirs, top: Path, interrupts: Interrupts) -> int:
    """The runs one after the other (a Ctrl-C ends the series), then their report unless skipped."""
    code, done = 0, 0
    for (sch, cfg), d in zip(variants, dirs):
        if sch:
            print(f"run.sh: scheme {sch} ({schemes.index(sch) + 1}/{len(schemes)})", file=sys.stderr)
        m = run_one(args, cfg, name, d, sch, interrupts)
        done += 1
        code = max(code, 0 if not m["aborted"] else 1)
        if interrupts.first is not None:
            break
    if done < len(variants):  # (a Ctrl-C just after a run ended well: the series is still cut short)
        left = ", ".join(sch for sch, _ in variants[done:])
        print(
            f"run.sh: {len(variants) - done} of {len(variants)} schemes not run (interrupted): {left}", file=sys.stderr
        )
        code = max(code, 1)
    if args.no_report:
        return code
    if interrupts.skip_report:
        print("run.sh: report skipped (Ctrl-C)", file=sys.stderr)
        return max(code, 1)
    if interrupts.first is not None:
        print("run.sh: writing the report (Ctrl-C again to skip it)", file=sys.stderr, flush=True)
    interrupts.in_report = True
    try:
        return max(code, _write_report(args, dirs, top))
    except SkipReport:
        print("\nrun.sh: report skipped (Ctrl-C)", file=sys.stderr)
        return max(code, 1)
    finally:
        interrupts.in_report = False


def _write_report(args, dirs, top: Path) -> int:
    """The report of the runs that wrote their metrics.json; 1 when it could not be written."""
    code = 0
    try:
        from usvuav_sim.analysis.report import write_report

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


def run_one(
    args, cfg: dict, name: str, run_dir: Path, scheme: str | None = None, interrupts: Interrupts | None = None
) -> dict:
    """Start the nodes of one configuration (of ``scheme``, when the run was asked for one), supervise
    them, write the bag and metrics.json."""
    interrupts = interrupts or Interrupts()
    if getattr(args, "single_process", False):
        return run_one_in_process(args, cfg, name, run_dir, scheme, interrupts)
    nodes, params, env = _prepare_run(args, cfg, name, run_dir)
    processes = _NodeProcesses(args, run_dir, nodes, params, env, interrupts)
    processes.cfg_plant = cfg["plant"]
    wall = processes.run()
    reason = processes.reason
    procs = processes.procs
    if procs.get("recorder") is not None and procs["recorder"].returncode not in (0, None):
        reason = reason or f"recorder exited with code {procs['recorder'].returncode}"
    if reason:
        _print_log_tails(run_dir, procs)
    metrics = run_fields(
        name,
        cfg,
        scheme,
        namespace=args.namespace,
        realtime_rate=cfg["plant"]["realtime_rate"],
        **({"mode": "external_plant" if args.external_plant else "free_run"} if cfg["plant"]["free_run"] else {}),
        **({"remappings": args.remappings} if getattr(args, "remappings", None) else {}),
        respawns=processes.respawns,
        aborted=reason is not None,
        reason=reason or "",
        wall_time_s=wall,
    )
    cfg["_namespace"] = args.namespace
    finish_metrics(run_dir, cfg, metrics, reached_s=processes.progress.t if processes.progress else None)
    print_summary(metrics, run_dir)
    return metrics


def _prepare_run(args, cfg: dict, name: str, run_dir: Path) -> tuple[list, Path, dict]:
    """run_dir/logs/ and params.yaml (``cfg`` given the bag's path and the nodes the plant waits for);
    returns the nodes ``(name, module)``, the params file and the nodes' environment."""
    (run_dir / "logs").mkdir(parents=True, exist_ok=True)
    cfg["recorder"]["bag_path"] = str((run_dir / "bag").resolve())
    nodes = nodes_for(cfg)
    if getattr(args, "external_plant", False):  # the vehicle is someone else's (docs/free-run.md)
        nodes = [(n, m) for n, m in nodes if n != "plant"]
    cfg["plant"]["wait_for_nodes"] = [n for n, _ in nodes if n != "plant"]
    params = run_dir / "params.yaml"
    write_params_file(cfg, params, args.namespace)
    env = ros_env()
    print(
        f"run.sh: scenario {name}, seed {cfg['plant']['seed']}, ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}, output {run_dir}",
        file=sys.stderr,
    )
    return nodes, params, env


def last_error(log: Path) -> str:
    """The line of a node's log that says why it died: the last exception's own line (the one a
    traceback ends with), else the last ERROR or FATAL line, else ''."""
    try:
        lines = [ln.rstrip() for ln in log.read_text(errors="replace").splitlines()]
    except OSError:
        return ""
    tb = max((i for i, ln in enumerate(lines) if ln.startswith("Traceback (most recent call last)")), default=None)
    if tb is not None:
        tail = [ln for ln in lines[tb + 1 :] if ln and not ln[0].isspace()]
        if tail:
            return tail[0]
    return next((ln for ln in reversed(lines) if "ERROR" in ln or "FATAL" in ln), "")


def death_reason(what: str, rc: int, log: Path) -> str:
    """``node guidance died with exit code 1: ValueError: ... (log: .../guidance.log)``: metrics.json's
    reason and the line run.sh prints."""
    why = last_error(log)
    how = f"exit code {rc}" + (
        f" (killed by {signal.Signals(-rc).name})" if rc < 0 and -rc in signal.valid_signals() else ""
    )
    return f"{what} with {how}" + (f": {why}" if why else "") + f" (log: {log})"


def _print_log_tails(run_dir: Path, procs: dict) -> None:
    """The last lines of each node's log that holds an error or a traceback, on stderr."""
    for n in procs:
        tail = (run_dir / "logs" / f"{n}.log").read_text().strip().splitlines()[-5:]
        if any("ERROR" in line or "Traceback" in line for line in tail):
            print(f"--- {n} log (last lines) ---\n" + "\n".join(tail), file=sys.stderr)


class _NodeProcesses:
    """The node processes of one run: started, watched (a dead one respawned with --respawn), and
    stopped in order; ``reason`` says why the run ended early (None when it did not)."""

    def __init__(self, args, run_dir: Path, nodes: list, params: Path, env: dict, interrupts: Interrupts):
        self.args, self.run_dir, self.nodes, self.params, self.env = args, run_dir, nodes, params, env
        self.interrupts = interrupts  # run.sh's Ctrl-C: its first signal stops the run
        self.procs: dict = {}
        self.logs: dict = {}
        self.cmds: dict = {}
        self.respawns: list = []
        self.reason = None
        self.progress = self.line = None
        self.t0 = None

    def run(self) -> float:
        """Start the nodes, supervise them to the end of the run, stop them; the wall time [s]."""
        self.t0 = time.monotonic()
        try:
            self._start()
            self._supervise()
        finally:
            self._stop_all()
            if self.progress is not None:
                self.progress.close()
            for f in self.logs.values():
                f.close()
        wall = time.monotonic() - self.t0
        if self.line is not None:
            self.line.close()
        return wall

    def _start(self) -> None:
        """A process per node, in start order, its output to run_dir/logs/<node>.log."""
        for n, module in self.nodes:
            self.logs[n] = open(self.run_dir / "logs" / f"{n}.log", "w")
            cmd = [sys.executable, "-m", module, "--ros-args", "--params-file", str(self.params)]
            if self.args.namespace:
                cmd += ["-r", f"__ns:={self.args.namespace}"]
            for rule in getattr(self.args, "remappings", []):
                cmd += ["-r", rule]
            self.cmds[n] = cmd
            self.procs[n] = subprocess.Popen(cmd, env=self.env, stdout=self.logs[n], stderr=subprocess.STDOUT)

    def _supervise(self) -> None:
        """Watch the nodes, with the progress line, until the plant exits, a signal comes or a node dies
        (and is not respawned)."""
        procs = self.procs
        self.progress = Progress(
            int(self.env["ROS_DOMAIN_ID"]), self.args.namespace, external=getattr(self.args, "external_plant", False)
        )
        self.line = ProgressLine(self.args.quiet)
        last_print = 0.0
        while True:
            self.progress.spin(0.1)
            if self.interrupts.first is not None:
                self.reason = f"interrupted by signal {signal.Signals(self.interrupts.first).name}"
                break
            if "plant" in procs:
                rc = procs["plant"].poll()
                if rc is not None:
                    if rc != 0:
                        self.reason = death_reason("plant exited", rc, self.run_dir / "logs" / "plant.log")
                    break
            elif self._external_done():
                break
            dead = [(n, p.returncode) for n, p in procs.items() if n != "plant" and p.poll() is not None]
            if dead:
                n, rc = dead[0]
                if self.args.respawn and n != "recorder":
                    self._respawn(n, rc)
                    continue
                self.reason = death_reason(f"node {n} died", rc, self.run_dir / "logs" / f"{n}.log")
                print(f"\nrun.sh: {self.reason}", file=sys.stderr)
                break
            now = time.monotonic()
            if now - last_print > 0.5:
                last_print = now
                self.line(self.progress.t, self.progress.progress)

    def _external_done(self) -> bool:
        """An external vehicle's run ends when the guidance says the path is finished, or at max_steps
        control periods of the vehicle's clock (the end the plant would have made)."""
        p, g = self.cfg_plant, self.progress
        if not g.started:  # no vehicle yet (the guidance waits for its first states and clock)
            if time.monotonic() - self.t0 > p["startup_timeout_s"]:
                self.reason = (
                    f"no vehicle: the guidance has not started within plant.startup_timeout_s = "
                    f"{p['startup_timeout_s']:g} s (is the vehicle publishing /clock and the states, under "
                    "the names the scenario's remappings give?)"
                )
                print(f"\nrun.sh: {self.reason}", file=sys.stderr)
                return True
            return False
        end = g.finished or g.step > p["max_steps"]  # (the guidance is a step ahead of the vehicle)
        if end and getattr(self, "_t_end", None) is None:
            self._t_end = time.monotonic()  # a moment for the last messages to reach the recorder
        return end and time.monotonic() - self._t_end > 1.0

    def _respawn(self, n: str, rc: int) -> None:
        """Node ``n`` (dead with exit code ``rc``) started again, the same command, the same log."""
        print(f"\nrun.sh: node {n} died with exit code {rc}: respawning it", file=sys.stderr)
        self.logs[n].write(f"\n--- run.sh: died with exit code {rc}, respawned ---\n")
        self.logs[n].flush()
        self.procs[n] = subprocess.Popen(self.cmds[n], env=self.env, stdout=self.logs[n], stderr=subprocess.STDOUT)
        self.respawns.append({"node": n, "exit_code": rc, "wall_s": round(time.monotonic() - self.t0, 3)})

    def _stop_all(self) -> None:
        """Every node stopped: the sources first, then the sinks."""
        # the end of a run or Ctrl-C: SIGINT, each node waits (bounded) until the recorder has
        # acknowledged what it sent; aborted because a node died (or one was respawned: its
        # dead incarnation stays matched): SIGTERM, stop now
        dead = bool(self.respawns) or (self.reason is not None and " died " in self.reason)
        sinks = ("recorder", "foxglove_bridge")  # they take what the others sent: stopped after them
        _stop(
            self.procs,
            [n for n, _ in self.nodes if n not in sinks],
            signal.SIGTERM if dead else signal.SIGINT,
            5.0 if dead else 40.0,
        )
        _stop(self.procs, [n for n in sinks if n in self.procs], signal.SIGINT, 20.0)


def run_one_in_process(
    args, cfg: dict, name: str, run_dir: Path, scheme: str | None = None, interrupts: Interrupts | None = None
) -> dict:
    """The --single-process mode: every node in this process (single_process.py)."""
    from usvuav_sim.run.single_process import run_single_process

    run_dir.mkdir(parents=True, exist_ok=True)
    write_params_file(cfg, run_dir / "params.yaml", args.namespace)
    res = run_single_process(cfg, run_dir, quiet=args.quiet, namespace=args.namespace)
    metrics = run_fields(
        name,
        cfg,
        scheme,
        namespace=args.namespace,
        realtime_rate=cfg["plant"]["realtime_rate"],
        mode="single_process",
        respawns=[],
        aborted=bool(res["aborted"]),
        reason=res.get("reason", ""),
        wall_time_s=res["wall_time_s"],
    )
    finish_metrics(run_dir, dict(cfg, _namespace=args.namespace), metrics)
    print_summary(metrics, run_dir)
    return metrics


def main(argv=None) -> None:
    args = parse_args(argv)
    for s in (signal.SIGINT, signal.SIGTERM):  # once the run's Interrupts are gone, run.sh is exiting:
        signal.signal(s, lambda signum, frame: None)  # a late Ctrl-C must not turn that into a traceback
    sys.exit(run(args))


if __name__ == "__main__":
    main()

"""Single-process mode: every node of a run in ONE process, one rclpy Context, one EventsExecutor.

The nodes are the same classes the multi-process run starts (usvuav_sim.run.system.NODES), each
given its validated parameters as ``parameter_overrides``; they publish the same
topics with the same QoS and the same lock-step protocol, so the bag and therefore
the metrics are the same as the multi-process run's for the same configuration and
seed (the steps are matched by stamps, not by timing). What changes is speed: no
process switches and no inter-process transport on the loop's critical path; the
messages between the nodes are delivered intra-process (`intra_process`: each
serialized message handed from the publisher to the in-process subscribers and to
the recorder, whose bag is written by a child process) while every topic is still
published on DDS for any other process to see.

Library entry point: :func:`run_single_process` (the ``--single-process`` mode of
run.sh). ``python -m usvuav_sim.run.single_process --scenario NAME --out DIR`` runs it
on its own and writes metrics.json like the launcher does.

Node logs (rcutils) go to this process's stderr, not to run_dir/logs/ as in the
multi-process mode; ``quiet`` also lowers the nodes' log level to WARN.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading
import time
import traceback
from datetime import datetime
from pathlib import Path

from usvuav_msgs_py.params import ConfigError, scenario_name, write_params_file
from usvuav_sim.analysis.runs import finish_metrics, run_fields
from usvuav_sim.run.interrupts import Interrupts
from usvuav_sim.run.intra_process import IntraProcessRoutes, Taps, in_process
from usvuav_sim.run.node_list import MODULES, NODE_CLASSES, nodes_for
from usvuav_sim.run.system import ProgressLine, default_domain_id, load_system_config, print_summary

PROGRESS_PERIOD_S = 0.5
DDS_PERIOD_S = 0.01  # while the loop runs intra-process: how often the executor looks at DDS


def _overrides(params: dict) -> list:
    """rclpy Parameter list from one node's validated parameters."""
    from rclpy.parameter import Parameter

    return [Parameter(k, value=v) for k, v in params.items()]


def _node_params(cfg: dict, names: list, run_dir: Path) -> dict:
    """Each node's parameters for this run: ``cfg``'s (copied), the bag in ``run_dir / "bag"``, the
    plant waiting for exactly the nodes in ``names``."""
    params = {n: dict(cfg[n]) for n in names}
    params["recorder"]["bag_path"] = str((run_dir / "bag").resolve())
    params["plant"]["wait_for_nodes"] = [n for n in names if n != "plant"]
    # the loop's messages go in-process: no discovery to let settle once every node is up (0.5 s of
    # every campaign run before)
    params["plant"]["startup_settle_s"] = 0.0
    return params


def run_single_process(
    cfg: dict,
    run_dir: Path,
    quiet: bool = False,
    progress_cb=None,
    *,
    domain_id: int | None = None,
    namespace: str = "",
    wall_limit_s: float = 3600.0,
    bag_in_child: bool = True,
) -> dict:
    """Run the system described by ``cfg`` with every node in this process; returns a summary.

    Parameters
    ----------
    cfg : validated configuration, ``{node: {param: value}}`` as from ``params.load_config``.
        Not modified: the bag always goes to ``run_dir / "bag"`` (what usvuav_sim.analysis.runs.compute_metrics
        reads) and the plant waits for exactly the nodes built here.
    run_dir : run folder; ``run_dir / "bag"`` must not exist yet.
    quiet : no progress line on stderr, node logs at WARN and above only.
    progress_cb : ``f(sim_t_s, path_fraction)``, called about every 0.5 s of wall time
        instead of the progress line.
    domain_id : ROS domain of the run's one Context; default ``$ROS_DOMAIN_ID``, or a
        pid-derived id when unset (as the launcher does). ``ROS_AUTOMATIC_DISCOVERY_RANGE``
        defaults to LOCALHOST (set in ``os.environ`` if unset), so tools on this host see the run.
    namespace : put every node under this namespace ("" or "/ns").
    wall_limit_s : the run is aborted after this much wall time [s].
    bag_in_child : the bag written by a child process (`BagWriterProcess`: the writing on another
        core, off the loop's), or, False, by this process (a campaign's worker, where every core
        runs a run and the child would take CPU from them; docs/performance.md).

    Returns
    -------
    dict with ``steps`` (states the plant published), ``wall_time_s`` (the whole call),
    ``startup_s`` (until the plant started step 0), ``lockstep_s`` (step 0 to the end),
    ``aborted``, ``reason``, ``exit_code``, ``lost_commands``, ``bag_messages``, ``nodes``.

    Raises ConfigError for a free run (``free_run: true``): it needs a process per node on the wall clock.

    SIGINT and SIGTERM (when called from the main thread) stop the loop; the bag is closed
    in every case, also when a node raises.
    """
    if cfg["plant"].get("free_run"):
        raise ConfigError(
            "free_run is not allowed in one process: the free run needs a process per node on the wall "
            "clock (run.sh --free-run)"
        )
    return _SingleProcessRun(
        cfg,
        run_dir,
        quiet,
        progress_cb,
        domain_id=domain_id,
        namespace=namespace,
        wall_limit_s=wall_limit_s,
        bag_in_child=bag_in_child,
    ).run()


class _SingleProcessRun:
    """One call of `run_single_process`: its Context, the nodes built, their executor, and ``out``,
    the dict it returns (filled in as the run goes; its cleanup always closes the bag first)."""

    def __init__(
        self,
        cfg: dict,
        run_dir: Path,
        quiet: bool,
        progress_cb,
        *,
        domain_id: int | None,
        namespace: str,
        wall_limit_s: float,
        bag_in_child: bool,
    ):
        self.t_call = time.monotonic()
        self.run_dir = Path(run_dir)
        self.quiet, self.progress_cb, self.namespace = quiet, progress_cb, namespace
        self.wall_limit_s, self.bag_in_child = wall_limit_s, bag_in_child
        self.names = [n for n, _ in nodes_for(cfg)]
        self.params = _node_params(cfg, self.names, self.run_dir)
        os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        self.domain_id = default_domain_id() if domain_id is None else domain_id
        self.stop_sig = None  # the signal that stopped the loop
        self.old_handlers: dict = {}
        self.ctx = None
        self.nodes: dict = {}
        self.routes = None
        self.taps = None
        self.attached: set = set()  # names of the nodes on the executor
        self.executor = None
        self.printer = None
        self.out: dict = {}
        self.t_started = self.t_done = None

    def run(self) -> dict:
        """Start, build the nodes, run the loop to its end; ``out`` (complete also when a node raises)."""
        self._start()
        try:
            if not self._build_nodes():
                return self.out
            self._attach_nodes()
            self._summarise(self._loop())
            return self.out
        finally:
            self._clean_up()

    def _on_signal(self, signum, frame) -> None:
        self.stop_sig = signum
        outer = self.old_handlers.get(signum)
        if isinstance(outer, Interrupts):  # run.sh's: it counts the Ctrl-Cs (a second skips the report)
            outer(signum, frame)

    def _start(self) -> None:
        """Signal handlers (from the main thread only), the run's Context, the progress line, ``out``."""
        import rclpy
        from rclpy.context import Context
        from rclpy.signals import SignalHandlerOptions

        if threading.current_thread() is threading.main_thread():
            self.old_handlers = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        self.ctx = Context()
        rclpy.init(args=[], context=self.ctx, domain_id=self.domain_id, signal_handler_options=SignalHandlerOptions.NO)
        if self.progress_cb is None and not self.quiet:
            self.progress_cb = self.printer = ProgressLine()
        self.out = {
            "steps": 0,
            "wall_time_s": 0.0,
            "startup_s": None,
            "lockstep_s": None,
            "aborted": True,
            "reason": "",
            "exit_code": 0,
            "lost_commands": 0,
            "bag_messages": 0,
            "nodes": self.names,
            "domain_id": self.domain_id,
        }

    def _build_nodes(self) -> bool:
        """The nodes in start order; False, ``out`` saying which and why, on a configuration error."""
        for n in self.names:
            try:
                self._build_node(n)
            except ConfigError as e:
                self.out.update(reason=f"node {n}: configuration error: {e}", exit_code=2)
                return False
        return True

    def _build_node(self, n: str) -> None:
        """Node ``n`` into ``nodes``: a tap (recorder, Foxglove bridge), or a node routed in-process."""
        import rclpy
        from rclpy.logging import LoggingSeverity

        cls = getattr(importlib.import_module(MODULES[n]), NODE_CLASSES[n])
        namespace = self.namespace
        if self.quiet:  # before the node exists: its constructor logs too
            rclpy.logging.get_logger(".".join([*namespace.strip("/").split("/"), n]).lstrip(".")).set_level(
                LoggingSeverity.WARN
            )
        if n in ("recorder", "foxglove_bridge"):  # the taps: fed by the publishers themselves
            self.nodes[n] = cls(
                context=self.ctx,
                namespace=namespace or None,
                parameter_overrides=_overrides(self.params[n]),
                tap=True,
                **({"bag_in_child": self.bag_in_child} if n == "recorder" else {}),
            )
            if n == "recorder":
                self.routes = IntraProcessRoutes(self.nodes[n].topic_types)
            self.taps = Taps(*(self.nodes[t] for t in ("recorder", "foxglove_bridge") if t in self.nodes))
        else:
            self.nodes[n] = in_process(cls, self.routes, self.taps)(
                context=self.ctx, namespace=namespace or None, parameter_overrides=_overrides(self.params[n])
            )

    def _attach_nodes(self) -> None:
        """Every node on the run's one executor."""
        from usvuav_msgs_py.runtime import make_executor

        self.executor = make_executor(self.ctx)
        for n, node in self.nodes.items():
            self.executor.add_node(node)
            self.attached.add(n)

    def _loop(self) -> str:
        """Spin and tick until the plant is done; why it stopped before ("" when it did not)."""
        plant, gui = self.nodes["plant"], self.nodes["guidance"]
        routes, executor, progress_cb = self.routes, self.executor, self.progress_cb
        ticks = [node.tick for node in self.nodes.values() if hasattr(node, "tick")]
        spin_timeout = plant.spin_timeout_s
        deadline = self.t_call + self.wall_limit_s
        next_progress = time.monotonic()
        reason = ""
        # the loop of runtime.run_node, for all nodes at once
        try:
            next_spin = 0.0
            while not plant.done:
                # the loop's messages (intra-process); DDS (the rest: start-up, services) when
                # the loop is idle, else every DDS_PERIOD_S (an idle spin_once costs ~80 us here)
                if not routes.drain():
                    executor.spin_once(timeout_sec=spin_timeout)
                elif time.monotonic() >= next_spin:
                    next_spin = time.monotonic() + DDS_PERIOD_S
                    executor.spin_once(timeout_sec=0.0)
                for tick in ticks:
                    tick()
                if self.t_started is None and plant.started:
                    self.t_started = time.monotonic()
                if self.stop_sig is not None:
                    reason = f"interrupted by signal {signal.Signals(self.stop_sig).name}"
                    break
                now = time.monotonic()
                if now > deadline:
                    reason = f"wall limit of {self.wall_limit_s:g} s reached at step {plant.k}"
                    break
                if progress_cb is not None and now >= next_progress:
                    next_progress = now + PROGRESS_PERIOD_S
                    progress_cb(plant.t_ns / 1e9, gui.progress)
        except Exception as e:  # a node raised in a callback or tick: the run stops, the bag is kept
            traceback.print_exc(file=sys.stderr)
            reason = f"a node raised {type(e).__name__}: {e} at step {plant.k}"
        self.t_done = time.monotonic()
        return reason

    def _summarise(self, reason: str) -> None:
        """The plant's count of steps, exit code and lost commands into ``out``."""
        plant = self.nodes["plant"]
        if plant.done and plant.exit_code != 0:
            reason = f"plant exited with code {plant.exit_code}"
        # nothing to drain: the recorder took every message when it was published
        self.out.update(
            steps=plant.k + 1 if plant.started else 0,
            aborted=bool(reason),
            reason=reason,
            exit_code=plant.exit_code if plant.exit_code else (1 if reason else 0),
            lost_commands=plant.lost_commands,
        )

    def _clean_up(self) -> None:
        """Whatever happened: the bag closed first, then the viewers, the nodes, the Context, the
        signal handlers; the times into ``out``."""
        import rclpy

        out, nodes = self.out, self.nodes
        if self.printer is not None:
            self.printer.close()
        if "recorder" in nodes:
            try:  # before anything else can fail: a closed bag is the run's record
                nodes["recorder"].close()
            except Exception as e:  # the bag writer failed: say so, and still clean up below
                traceback.print_exc(file=sys.stderr)
                out.update(
                    aborted=True,
                    exit_code=out["exit_code"] or 1,
                    reason="; ".join(r for r in (out["reason"], f"bag not closed: {e}") if r),
                )
            out["bag_messages"] = nodes["recorder"].bag.count
        if "foxglove_bridge" in nodes:
            try:
                nodes["foxglove_bridge"].close()
            except Exception:  # the run stands without its viewers; say why, clean up below
                traceback.print_exc(file=sys.stderr)
        for n, node in nodes.items():
            if n in self.attached:
                self.executor.remove_node(node)
            node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)
        for s, h in self.old_handlers.items():
            signal.signal(s, h)
        now = time.monotonic()
        out["wall_time_s"] = now - self.t_call
        if self.t_started is not None:
            out["startup_s"] = self.t_started - self.t_call
            out["lockstep_s"] = (self.t_done or now) - self.t_started


# ---------------------------------------------------------------- command line


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m usvuav_sim.run.single_process",
        description="Run a usvuav scenario with every node in one process.",
    )
    ap.add_argument("--scenario", default="mission", help="scenario name in config/scenarios or a YAML file")
    ap.add_argument("--out", type=Path, help="run folder (default runs/<scenario>-<time>-sp)")
    ap.add_argument("--seed", type=int, help="seed of the run's random generator (overrides the scenario)")
    ap.add_argument("--quiet", action="store_true", help="no progress line, node logs at WARN")
    ap.add_argument("--wall-limit", type=float, default=3600.0, help="abort after this many wall seconds")
    args = ap.parse_args(argv)
    overrides = {"/**": {"seed": args.seed}} if args.seed is not None else {}
    overrides["foxglove_bridge"] = {"enabled": False}  # (live viewing: run.sh --viz --single-process)
    try:
        cfg = load_system_config(args.scenario, overrides)
    except ConfigError as e:
        print(f"single_process: configuration error: {e}", file=sys.stderr)
        sys.exit(2)
    name = scenario_name(args.scenario)
    run_dir = args.out or Path("runs") / f"{name}-{datetime.now().strftime('%Y%m%d-%H%M%S')}-sp"
    if (run_dir / "bag").exists():
        print(f"single_process: {run_dir}/bag already exists: choose another --out", file=sys.stderr)
        sys.exit(2)
    run_dir.mkdir(parents=True, exist_ok=True)
    write_params_file(cfg, run_dir / "params.yaml")
    res = run_single_process(cfg, run_dir, quiet=args.quiet, wall_limit_s=args.wall_limit)
    metrics = run_fields(
        name,
        cfg,
        namespace="",
        realtime_rate=cfg["plant"]["realtime_rate"],
        aborted=res["aborted"],
        reason=res["reason"],
        wall_time_s=res["wall_time_s"],
        single_process=res,
    )
    finish_metrics(run_dir, cfg, metrics)
    print_summary(metrics, run_dir)
    sys.exit(1 if metrics["aborted"] else 0)


if __name__ == "__main__":
    main()

"""A campaign's runs on Dask distributed: a ``LocalCluster`` on this machine by default (every
socket of it on 127.0.0.1), or any scheduler (``--scheduler tls://HOST:PORT --tls-dir DIR``:
``dask scheduler`` / ``dask worker`` on other hosts, over mutual TLS, ``campaign.tls``).

Workers need no shared disk: a task runs in a temporary folder on its worker and returns the run's
metrics.json content and, when the campaign keeps bags, the bag as a tar's bytes; the client writes
them with its own params.yaml of the run (``write_result``), each run's metrics.json atomically as
it arrives. A worker takes its ROS domain from a per-host lock file (``claim_domain``), so workers
of several clients on one host do not meet. A task whose worker dies is run again by the
scheduler (up to its ``distributed.scheduler.allowed-failures``, 3), on another worker or on the
restarted one; a task that fails for good (``KilledWorker``, or an error of its environment)
writes nothing, so the next call of the campaign runs it again. A campaign prints the scheduler's
dashboard address at its start (``dashboard_line``; the LocalCluster's on a free port of
127.0.0.1, bokeh is pinned).
"""

from __future__ import annotations

import io
import logging
import os
import shutil
import socket
import sys
import tarfile
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

# config/dask/usvuav.yaml: the Dask settings of a campaign. A run is one long CPU-bound task, and
# the cluster's polling comes out of the runs' cores (docs/performance.md, "Campaigns").
DASK_CONFIG_FILE = Path("dask") / "usvuav.yaml"  # under config/


def cluster_config() -> dict:
    """The settings of config/dask/usvuav.yaml as dotted keys (``distributed.admin.tick.interval``):
    dask.config.set replaces a nested mapping whole."""
    from usvuav_msgs_py.params import config_dir, flatten, read_yaml_mapping

    return flatten(read_yaml_mapping(config_dir() / DASK_CONFIG_FILE, "Dask settings"))


def loopback_profile() -> Path:
    """config/dds/fastdds_loopback.xml: a run's DDS on this host's loopback and shared memory only."""
    from usvuav_msgs_py.params import config_dir

    return config_dir() / "dds" / "fastdds_loopback.xml"


_DOMAIN = {"id": None}  # the worker process's ROS domain


def claim_domain(base: int) -> int:
    """This worker process's ROS domain (``system.claim_domain``: a per-host lock, held until the
    process ends), with discovery on this host and its DDS on this host only
    (:func:`loopback_profile`)."""
    from usvuav_sim.run.system import claim_domain as claim

    if _DOMAIN["id"] is not None:
        return _DOMAIN["id"]
    d = claim(base)
    _DOMAIN["id"] = d
    os.environ["ROS_DOMAIN_ID"] = str(d)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    # DDS on loopback and shared memory only (the file says why), unless the host set a profile
    os.environ.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE", str(loopback_profile()))
    return d


def run_remote(task: tuple) -> dict:
    """Worker: one configuration in single-process mode in a temporary folder; returns
    {name, status, metrics, bag_tar (bytes or None), wall_s} (the client writes params.yaml itself)."""
    from usvuav_msgs_py import params as P
    from usvuav_sim.analysis.runs import finish_metrics, run_fields
    from usvuav_sim.run.single_process import run_single_process

    campaign_block, cfg, keep_bags, wall_limit, domain_base = task
    t0 = time.monotonic()
    where = {"host": socket.gethostname(), "worker": None}  # recorded in metrics.json's campaign block
    try:
        from distributed import get_worker

        worker = get_worker()
        if worker.state.nthreads != 1:  # two runs at once in one process would share its domain
            raise RuntimeError("usvuav runs need single-threaded Dask workers: start them with --nthreads 1")
        where["worker"] = worker.address
    except ValueError:  # not on a worker (called directly)
        pass
    domain = claim_domain(domain_base)
    work = Path(tempfile.mkdtemp(prefix="usvuav-run-"))
    try:
        try:
            # the bag written in this process: a campaign keeps every core busy with a run of its own,
            # where a writer child's start and pipe are CPU taken from the runs (docs/performance.md)
            res = run_single_process(
                cfg, work, quiet=True, domain_id=domain, wall_limit_s=wall_limit, bag_in_child=False
            )
        except Exception as e:  # a run that cannot start is a result too
            res = {"aborted": True, "reason": f"{type(e).__name__}: {e}", "wall_time_s": time.monotonic() - t0}
        out = {"name": campaign_block["run"], "bag_tar": None}
        metrics = run_fields(
            P.scenario_name(campaign_block["base"]),
            cfg,
            campaign_block["scheme"],
            aborted=bool(res.get("aborted")),
            reason=res.get("reason", ""),
            wall_time_s=res.get("wall_time_s", 0.0),
            single_process=res,
            campaign=dict(campaign_block, domain_id=domain, **where),
        )
        finish_metrics(work, cfg, metrics)
        if keep_bags and (work / "bag").is_dir():
            buf = io.BytesIO()
            with tarfile.open(fileobj=buf, mode="w:gz") as tar:
                tar.add(work / "bag", arcname="bag")
            out["bag_tar"] = buf.getvalue()
        return dict(
            out,
            status="aborted" if metrics["aborted"] else "done",
            metrics=metrics,
            reason=metrics["reason"],
            wall_s=time.monotonic() - t0,
        )
    finally:
        shutil.rmtree(work, ignore_errors=True)


def write_result(run_dir: Path, result: dict, params_yaml: str) -> None:
    """Client: a finished task's files in ``run_dir`` (a stale metrics.json removed first, the new one
    written last and atomically: a run with a metrics.json beside its params.yaml is complete, and a
    campaign resumed later skips it, ``campaign.is_done``). ``params_yaml`` is the client's own text
    of the run's configuration, the one ``is_done`` compares with: a worker's, written by another
    host's PyYAML, could differ in form and make every resumed run look stale."""
    from usvuav_sim.analysis.runs import write_metrics

    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "metrics.json").unlink(missing_ok=True)  # a kill before the new one leaves the run to do
    (run_dir / "params.yaml").write_text(params_yaml)
    if result.get("bag_tar"):
        if (run_dir / "bag").exists():
            shutil.rmtree(run_dir / "bag")
        with tarfile.open(fileobj=io.BytesIO(result["bag_tar"]), mode="r:gz") as tar:
            tar.extractall(run_dir, filter="data")
    write_metrics(run_dir, result["metrics"])


class SchedulerError(RuntimeError):
    """The scheduler could not be reached, or refused this client (one line, for the command line)."""


def _connect(Client, scheduler, security):
    """A Client on ``scheduler`` with ``security``; a refusal as :class:`SchedulerError` saying why."""
    try:
        return Client(scheduler, security=security)
    except OSError as e:  # (distributed's CommClosedError and TimeoutError are OSErrors)
        why = str(e).split(". Check")[0] or type(e).__name__
        if ">: " in why:  # distributed's "in <TCP (closed) local=... remote=...>: ConnectionResetError: ..."
            why = why.split(">: ", 1)[1]
        verify = str(getattr(e.__cause__, "verify_message", "") or "")  # the SSL error under distributed's
        if "expired" in verify or "not yet valid" in verify:
            why = f"TLS: {verify} (the scheduler's certificate: its folder needs renewing, usvuav-tls new)"
        elif "TLS certificate does not match" in str(e) or verify:
            why = (
                "TLS certificate does not match: the scheduler's certificate and this client's --tls-dir "
                "are not signed by one CA (give every side the same `usvuav-tls new` folder)"
            )
        elif security is None and "reset by peer" in str(e):
            why += " (a tls:// scheduler? then --scheduler tls://... --tls-dir DIR)"
        raise SchedulerError(f"cannot use the scheduler at {scheduler}: {why}") from None


@contextmanager
def dask_client(jobs: int, scheduler: str | None = None, security=None):
    """A Client on ``scheduler`` (with ``security``, a ``distributed.security.Security``, for a tls://
    one: ``tls.security_of``), or on a LocalCluster of ``jobs`` single-threaded worker processes
    (with :func:`cluster_config`; a scheduler of your own has its own settings), every one of its
    sockets and its dashboard on 127.0.0.1; both closed on leaving."""
    import dask
    from distributed import Client, LocalCluster

    cluster = None
    if scheduler is None:
        with dask.config.set(cluster_config()):
            # host: the scheduler and the workers listen on loopback only (tests/test_campaign_tls.py
            # checks every listening socket of a local campaign)
            cluster = LocalCluster(
                n_workers=jobs,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address="127.0.0.1:0",
                silence_logs=logging.ERROR,
            )
    try:
        client = _connect(Client, scheduler or cluster, security)
        try:
            yield client
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close(timeout=10)


def dashboard_line(client) -> str:
    """The line a campaign prints at its start: the scheduler's dashboard address, or why it has none
    (``client.dashboard_link`` alone cannot tell: without bokeh it still names the scheduler's bare
    HTTP server)."""

    def on_scheduler():  # (a local function: pickled by value, the scheduler need not import ours)
        import importlib.util
        import sys

        return ("distributed.dashboard.scheduler" in sys.modules, importlib.util.find_spec("bokeh") is not None)

    try:
        running, bokeh = client.run_on_scheduler(on_scheduler)
    except Exception as e:  # a scheduler that refuses to run functions: say so, the campaign goes on
        return f"campaign: dashboard: unknown ({type(e).__name__}: {e})"
    if running:
        return f"campaign: dashboard {client.dashboard_link}"
    why = "the scheduler runs without one" if bokeh else "bokeh not installed on the scheduler's host"
    return f"campaign: dashboard: none ({why})"


def run_on(client, tasks: list, run_dirs: list, on_result) -> list:
    """Submit ``tasks`` (run_remote's) to ``client``; as each finishes, write its files into its run
    folder and call ``on_result(result)``. Returns the results, in the order they came."""
    from distributed import as_completed

    from usvuav_msgs_py import params as P

    results = []
    futures = {client.submit(run_remote, t, pure=False): (t, d) for t, d in zip(tasks, run_dirs)}
    for fut in as_completed(futures):
        task, run_dir = futures.pop(fut)
        try:
            r = fut.result()
        except Exception as e:  # its workers died (KilledWorker) or its environment failed: nothing
            r = {
                "name": task[0]["run"],
                "status": "failed",  # written, the next call runs it again
                "reason": f"task failed: {type(e).__name__}: {e}",
            }
        fut.release()
        if r["status"] in ("done", "aborted"):
            write_result(Path(run_dir), r, P.params_text(task[1]))
        r.pop("bag_tar", None)  # (written: not kept in memory for the rest of the campaign)
        results.append(r)
        on_result(r)
    return results


def run_tasks(
    tasks: list, run_dirs: list, jobs: int, scheduler: str | None, on_result, quiet: bool = False, security=None
) -> list:
    """Run ``tasks`` on a LocalCluster of ``jobs`` workers, or on ``scheduler`` (:func:`dask_client`),
    writing each result as it arrives (:func:`run_on`); the dashboard line first, on stderr."""
    with dask_client(jobs, scheduler, security) as client:
        if not quiet:
            print(dashboard_line(client), file=sys.stderr, flush=True)
        return run_on(client, tasks, run_dirs, on_result)

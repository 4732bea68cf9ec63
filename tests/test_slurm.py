"""Campaigns on Slurm (issue 15): the guide's dask-jobqueue recipe (docs/campaigns.md) against a real Slurm.

A one-node Slurm (munged, slurmctld, slurmd from Debian's packages, which `.ci/run` installs) is
brought up in a temporary folder of its own (its own munge key and socket, its own ports, state and
logs; nothing in /etc), `SLURMCluster` submits two batch jobs to it, each a single-threaded Dask
worker, and the campaign runs on them through ``scheduler=``, as ``campaign.sh --scheduler`` does.
Skipped, with the reason, where those programs are missing or the test does not run as root (a
slurmd that starts jobs must).
"""

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import free_port, write_tiny_campaign

from usvuav_sim.analysis import table1 as T1
from usvuav_sim.campaign import engine

ROOT = Path(__file__).resolve().parents[1]
PROGRAMS = ("munged", "slurmctld", "slurmd", "sinfo", "squeue", "sbatch", "scancel")
# the daemons live in /usr/sbin, which a user's PATH may not hold
BIN = {p: shutil.which(p, path=os.pathsep.join([os.environ.get("PATH", ""), "/usr/sbin", "/sbin"])) for p in PROGRAMS}
_missing = [p for p, path in BIN.items() if path is None]
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        bool(_missing) or os.geteuid() != 0,
        reason=f"no Slurm here (missing: {', '.join(_missing)})"
        if _missing
        else "slurmd must run as root to start jobs",
    ),
]


def _memory_mb() -> int:
    """What the node may offer (slurmd refuses a node that has less than its RealMemory)."""
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemTotal:"):
            return max(1, int(line.split()[1]) // 1024 // 2)
    return 1000


def _slurm_conf(d: Path, host: str, munge_socket: Path) -> str:
    return "\n".join(
        [
            # the node's name is the host's (slurmd checks it), its address loopback: no name lookup
            "ClusterName=usvuav_test",
            f"SlurmctldHost={host}(127.0.0.1)",
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            f"AuthInfo=socket={munge_socket}",
            "CredType=cred/munge",
            f"SlurmctldPort={free_port()}",
            f"SlurmdPort={free_port()}",
            f"StateSaveLocation={d / 'state'}",
            f"SlurmdSpoolDir={d / 'spool'}",
            f"SlurmctldPidFile={d / 'slurmctld.pid'}",
            f"SlurmdPidFile={d / 'slurmd.pid'}",
            f"SlurmctldLogFile={d / 'slurmctld.log'}",
            f"SlurmdLogFile={d / 'slurmd.log'}",
            # no cgroups in a container or a small VM: plain process tracking, no task binding
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "MpiDefault=none",
            "SchedulerType=sched/backfill",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_CPU",
            "ReturnToService=2",
            f"NodeName={host} NodeAddr=127.0.0.1 CPUs={os.cpu_count()} RealMemory={_memory_mb()} State=UNKNOWN",
            "PartitionName=compute Nodes=ALL Default=YES MaxTime=60 State=UP",
            "",
        ]
    )


def _stop(pid_file: Path) -> None:
    """SIGTERM the daemon of this pid file, SIGKILL after 15 s; nothing if it is gone."""
    try:
        pid = int(pid_file.read_text().split()[0])
        os.kill(pid, signal.SIGTERM)
        t_end = time.monotonic() + 15
        while time.monotonic() < t_end:
            os.kill(pid, 0)
            time.sleep(0.1)
        os.kill(pid, signal.SIGKILL)
    except (OSError, ValueError, IndexError):  # no pid file, or the process has ended
        return


def _cancel_jobs() -> None:
    """Cancel the test Slurm's jobs and wait (30 s at most) until none is left: slurmd stopped
    first would leave their slurmstepd and Dask workers behind."""
    try:
        subprocess.run([BIN["scancel"], "--partition=compute"], capture_output=True, timeout=30)
        t_end = time.monotonic() + 30
        while time.monotonic() < t_end:
            p = subprocess.run([BIN["squeue"], "-h"], capture_output=True, text=True, timeout=30)
            if p.returncode != 0 or not p.stdout.strip():
                return
            time.sleep(0.3)
    except (subprocess.TimeoutExpired, OSError):
        return


@pytest.fixture
def slurm(tmp_path_factory, monkeypatch):
    """A one-node Slurm of its own; SLURM_CONF points at it for this test."""
    d = tmp_path_factory.mktemp("slurm")
    for sub in ("state", "spool", "munge", "jobs"):
        (d / sub).mkdir(mode=0o700)
    m = d / "munge"
    key = m / "munge.key"
    key.write_bytes(os.urandom(1024))
    key.chmod(0o400)
    sock = m / "munge.socket"
    host = socket.gethostname().split(".")[0]
    conf = d / "slurm.conf"
    conf.write_text(_slurm_conf(d, host, sock))
    monkeypatch.setenv("SLURM_CONF", str(conf))  # (undone after this fixture's teardown)
    try:
        subprocess.run(
            [
                BIN["munged"],
                "--force",
                f"--key-file={key}",
                f"--socket={sock}",
                f"--pid-file={m / 'munged.pid'}",
                f"--log-file={m / 'munged.log'}",
                f"--seed-file={m / 'munged.seed'}",
            ],
            check=True,
            timeout=30,
            capture_output=True,
        )
        subprocess.run([BIN["slurmctld"], "-f", str(conf)], check=True, timeout=30, capture_output=True)
        subprocess.run([BIN["slurmd"], "-f", str(conf), "-N", host], check=True, timeout=30, capture_output=True)
        t_end = time.monotonic() + 60
        state = ""
        while state != "idle":
            if time.monotonic() > t_end:
                log = (d / "slurmctld.log").read_text()[-2000:] if (d / "slurmctld.log").exists() else ""
                raise AssertionError(f"Slurm's node not idle after 60 s (sinfo: {state!r}); slurmctld.log:\n{log}")
            time.sleep(0.3)
            p = subprocess.run([BIN["sinfo"], "-h", "-o", "%T"], capture_output=True, text=True, timeout=30)
            state = p.stdout.strip()
        yield d
    finally:
        _cancel_jobs()
        for f in ("slurmd.pid", "slurmctld.pid", "munge/munged.pid"):
            _stop(d / f)


def test_campaign_on_slurm_gives_the_local_results(slurm, tmp_path):
    """SLURMCluster (dask-jobqueue) submits two single-threaded workers as batch jobs, over mutual
    TLS as the guide's recipe (``security=cluster_security(folder)``); the campaign runs on them
    with the local cluster's results.csv, every run once, each on one of the two jobs."""
    import json

    from dask_jobqueue import SLURMCluster
    from distributed import Client

    from usvuav_sim.campaign.tls import cluster_security, make_tls_dir, security_of

    tls = tmp_path / "tls"
    make_tls_dir(tls)

    camp = write_tiny_campaign(tmp_path)
    local = tmp_path / "local"
    engine.run_campaign(camp, out=local, jobs=2, quiet=True)

    with SLURMCluster(
        queue="compute",
        cores=1,
        processes=1,
        memory="1GB",
        walltime="00:15:00",
        python=sys.executable,
        log_directory=str(slurm / "jobs"),
        job_script_prologue=[f"export DASK_CONFIG={ROOT / 'config' / 'dask'}"],
        security=cluster_security(tls),
        protocol="tls://",
        worker_extra_args=["--no-dashboard", "--dashboard-address", "127.0.0.1:0"],  # as docs/campaigns.md
        scheduler_options={"host": "127.0.0.1", "port": 0, "dashboard_address": "127.0.0.1:0"},
    ) as cluster:
        script = cluster.job_script()
        assert "#SBATCH -p compute" in script and "--nthreads 1" in script, script
        assert f"--tls-ca-file {tls / 'ca.pem'}" in script and cluster.scheduler_address.startswith("tls://"), script
        assert "--dashboard-address 127.0.0.1:0" in script, script  # the workers' HTTP server on loopback
        cluster.scale(jobs=2)
        with Client(cluster, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
            workers = set(c.scheduler_info()["workers"])
        jobs = subprocess.run([BIN["squeue"], "-h", "-o", "%j %T"], capture_output=True, text=True, timeout=30).stdout
        assert jobs.split().count("RUNNING") == 2, jobs  # the workers are Slurm's jobs
        remote = tmp_path / "remote"
        summary = engine.run_campaign(
            camp, out=remote, jobs=2, quiet=True, scheduler=cluster.scheduler_address, security=security_of(tls)
        )
    assert (summary["executed"], summary["aborted"]) == (4, 0)
    rows_remote = T1.read_results_csv(remote / "results.csv")
    assert len({r["name"] for r in rows_remote}) == 4
    assert rows_remote == T1.read_results_csv(local / "results.csv")
    ran_on = {json.loads(f.read_text())["campaign"]["worker"] for f in remote.glob("*/metrics.json")}
    assert ran_on <= workers and all(w.startswith("tls://") for w in workers), (ran_on, workers)

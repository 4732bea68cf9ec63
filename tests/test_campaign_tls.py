"""Campaigns across hosts over mutual TLS (campaign/tls.py, the guide's "Campaigns on several hosts" (docs/campaigns.md)).

The TLS folder (owner-only, a CA and one certificate it signed); the scheduler rule of
campaign.sh (tls:// needs the folder, tcp:// only on loopback unless --insecure); a campaign
through a TLS scheduler and two TLS workers gives the local cluster's results; a client of another
cluster is refused with nothing run; the local cluster listens on 127.0.0.1 only; the guide's
multi-host block runs command by command on this host.
"""

import json
import os
import re
import shlex
import socket
import stat
import subprocess
import sys
import threading
import time
import urllib.request

import pytest
from conftest import ROOT, free_port, write_tiny_campaign

from usvuav_msgs_py.params import ConfigError
from usvuav_sim.analysis import table1 as T1
from usvuav_sim.campaign import engine
from usvuav_sim.campaign.tls import check_scheduler, make_tls_dir, security_of, split_address

pytestmark = pytest.mark.slow

ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


def _campaign_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "usvuav_sim.campaign", *map(str, args)],
        cwd=cwd,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture(scope="module")
def tls_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("tls") / "cluster"
    make_tls_dir(d, ["alpha", "10.0.0.7"])
    return d


def test_the_folder_is_owner_only_and_its_certificate_is_the_cas(tls_dir, tmp_path):
    from cryptography import x509

    assert stat.S_IMODE(tls_dir.stat().st_mode) == 0o700
    assert sorted(p.name for p in tls_dir.iterdir()) == ["ca.pem", "cert.pem", "key.pem"]
    assert all(stat.S_IMODE(p.stat().st_mode) == 0o600 for p in tls_dir.iterdir())
    ca = x509.load_pem_x509_certificate((tls_dir / "ca.pem").read_bytes())
    cert = x509.load_pem_x509_certificate((tls_dir / "cert.pem").read_bytes())
    cert.verify_directly_issued_by(ca)  # raises if the CA did not sign it
    assert ca.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    assert not cert.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    names = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    assert {"localhost", "alpha"} <= set(names.get_values_for_type(x509.DNSName))
    assert {str(a) for a in names.get_values_for_type(x509.IPAddress)} == {"127.0.0.1", "10.0.0.7"}
    security_of(tls_dir)  # loads
    with pytest.raises(ConfigError, match="not empty"):
        make_tls_dir(tls_dir)
    # the command, a second folder: another CA, which does not sign the first folder's certificate
    p = subprocess.run(
        [sys.executable, "-m", "usvuav_sim.campaign.tls", "new", str(tmp_path / "other")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 0 and "owner-only" in p.stderr, p.stderr
    other = x509.load_pem_x509_certificate((tmp_path / "other" / "ca.pem").read_bytes())
    from cryptography.exceptions import InvalidSignature

    with pytest.raises((InvalidSignature, ValueError)):
        cert.verify_directly_issued_by(other)


def test_a_bad_folder_is_refused_in_one_line(tls_dir, tmp_path):
    import shutil

    with pytest.raises(ConfigError, match="no such folder"):
        security_of(tmp_path / "none")
    bad = tmp_path / "bad"
    shutil.copytree(tls_dir, bad)
    (bad / "key.pem").chmod(0o644)
    with pytest.raises(ConfigError, match=r"key.pem is readable by others \(mode 0644\): chmod 600"):
        security_of(bad)
    (bad / "key.pem").chmod(0o600)
    (bad / "cert.pem").write_text("not a certificate\n")
    with pytest.raises(ConfigError, match="cert.pem is not a certificate"):
        security_of(bad)
    make_tls_dir(bad, days=1, force=True)
    import datetime
    from unittest import mock

    later = datetime.datetime.now(datetime.UTC) + datetime.timedelta(days=2)
    with mock.patch("usvuav_sim.campaign.tls.datetime") as dt:
        dt.datetime.now.return_value = later
        dt.timezone = datetime.timezone
        with pytest.raises(ConfigError, match="cert.pem expired on"):
            security_of(bad)
    (bad / "ca.pem").unlink()
    with pytest.raises(ConfigError, match="ca.pem missing"):
        security_of(bad)


@pytest.mark.parametrize(
    "address,tls,insecure,error",
    [
        ("tls://alpha:8786", True, False, None),
        ("tcp://127.0.0.1:8786", False, False, None),
        ("tcp://localhost:8786", False, False, None),
        ("tcp://[::1]:8786", False, False, None),
        ("127.0.0.1:8786", False, False, None),  # Dask's default scheme, tcp
        ("tcp://alpha:8786", False, True, None),  # said so
        ("tls://alpha:8786", False, False, "give the cluster's TLS folder with --tls-dir"),
        ("tcp://alpha:8786", False, False, "refused: plain tcp:// lets anyone who reaches alpha's port run code"),
        ("tcp://192.0.2.7:8786", False, False, "use tls://192.0.2.7:8786 with --tls-dir DIR"),
        ("alpha:8786", False, False, "refused: plain tcp://"),
        ("tcp://127.0.0.1:8786", True, False, "must then be tls://"),
        ("ucx://alpha:8786", False, False, "must be tls://"),
        ("tcp://::1:8786", False, False, "an IPv6 address needs brackets"),
        ("tls://::1:8786", True, False, "an IPv6 address needs brackets"),
        ("tls://[::1]:8786", True, False, None),
    ],
)
def test_the_scheduler_rule(address, tls, insecure, error, tls_dir):
    if error is None:
        check_scheduler(address, tls_dir if tls else None, insecure)
    else:
        with pytest.raises(ConfigError, match=re.escape(error)):
            check_scheduler(address, tls_dir if tls else None, insecure)


def test_split_address():
    assert split_address("tls://alpha:8786") == ("tls", "alpha")
    assert split_address("[::1]:8786") == ("tcp", "::1")
    assert split_address("tcp://10.0.0.7") == ("tcp", "10.0.0.7")


def test_campaign_sh_refuses_plain_tcp_to_another_host_before_anything(tmp_path):
    camp = write_tiny_campaign(tmp_path)
    out = tmp_path / "out"
    p = _campaign_cli(camp, "--out", out, "--scheduler", "tcp://192.0.2.7:8786", "--quiet")
    assert p.returncode == 2, p.stderr
    (line,) = p.stderr.strip().splitlines()  # one line, no traceback
    assert (
        line.startswith("campaign: configuration error: --scheduler tcp://192.0.2.7:8786: refused")
        and "--insecure" in line
    ), line
    assert not out.exists()
    p = _campaign_cli(camp, "--out", out, "--tls-dir", tmp_path, "--quiet")
    assert p.returncode == 2 and "--tls-dir needs --scheduler" in p.stderr, p.stderr


def _sockets_of(pids: set) -> set:
    """(kind, pid, ip, port) of every TCP listening socket and every unconnected UDP socket of ``pids``."""
    import psutil

    seen = set()
    for c in psutil.net_connections(kind="inet"):
        if c.pid not in pids:
            continue
        if c.type == socket.SOCK_STREAM and c.status == psutil.CONN_LISTEN:
            seen.add(("tcp", c.pid, c.laddr.ip, c.laddr.port))
        elif c.type == socket.SOCK_DGRAM and not c.raddr:
            seen.add(("udp", c.pid, c.laddr.ip, c.laddr.port))
    return seen


def _family(pid: int) -> set:
    import psutil

    try:
        me = psutil.Process(pid)
        return {pid, *(p.pid for p in me.children(recursive=True))}
    except psutil.NoSuchProcess:
        return set()


def _local_campaign_watching_sockets(camp, out) -> list:
    """The campaign on its local cluster; the sockets (:func:`_sockets_of`) its processes (this one
    and its children: scheduler, workers, nannies) held, sampled every 50 ms while it ran: a set per
    sample."""
    done, samples = [], []
    th = threading.Thread(target=lambda: done.append(engine.run_campaign(camp, out=out, jobs=2, quiet=True)))
    th.start()
    while th.is_alive():
        samples.append(_sockets_of(_family(os.getpid())))
        time.sleep(0.05)
    th.join()
    assert done and done[0]["executed"] == 4 and done[0]["aborted"] == 0
    return samples


def _dds_ports(domain: int) -> set:
    """The RTPS ports of ``domain`` (PB 7400, DG 250; the participant's unicast ports 10 + 2 p and
    11 + 2 p, p < 120; the multicast ones 0 and 1)."""
    base = 7400 + 250 * domain
    return {base, base + 1} | {base + 10 + 2 * p + k for p in range(120) for k in (0, 1)}


def _rtps_readers_outside_loopback(seen: set, domains: set) -> tuple[set, set]:
    """(the loopback RTPS reader sockets, the sockets outside loopback on a reader port) of one
    sample ``seen``. A run's participant p reads on the pair 10 + 2 p, 11 + 2 p of its domain (with
    multicast, on the pair 0, 1 too): its reader ports are those its loopback sockets hold. Outside
    loopback a process also holds Fast DDS's send sockets (rmw_fastrtps's own UDP transport under
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST: port 0, so an ephemeral port on 0.0.0.0 and on each
    interface, never read); the kernel gives none of them a port a reader holds at that moment, but
    one may land in the 240-port range of :func:`_dds_ports`, so the range alone cannot tell them
    apart. A participant bound outside loopback holds both ports of a pair there: that is flagged."""
    loopback = {"127.0.0.1", "::1"}
    udp = {s for s in seen if s[0] == "udp"}
    in_range = set().union(*map(_dds_ports, domains))
    readers = {s for s in udp if s[2] in loopback and s[3] in in_range}
    pair = lambda port: {port, port + 1} if port % 2 == 0 else {port - 1, port}  # noqa: E731  the 2 p, 2 p + 1 ports
    ports = {(pid, q) for _, pid, _, port in readers for q in pair(port)}
    wide = {(pid, port) for _, pid, ip, port in udp if ip not in loopback and port in in_range}
    outside = {
        s
        for s in udp
        if s[2] not in loopback
        and (s[1], s[3]) in wide
        and ((s[1], s[3]) in ports or {(s[1], q) for q in pair(s[3])} <= wide)
    }
    return readers, outside


def _start(cmd: list, log) -> subprocess.Popen:
    return subprocess.Popen(
        cmd,
        env=dict(ENV, DASK_CONFIG=str(ROOT / "config" / "dask")),
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )


def _stop(procs) -> None:
    import signal

    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=20)


def test_a_campaign_over_tls_gives_the_local_results_and_a_stranger_is_refused(tls_dir, tmp_path):
    """A TLS scheduler and two TLS workers on this host; the campaign through campaign.sh's command
    line gives the local cluster's results.csv; a client holding another cluster's folder, and a
    plain tcp:// client, are refused at once with one line, nothing run. The local campaign, while
    it runs, listens on 127.0.0.1 only."""
    camp = write_tiny_campaign(tmp_path)
    local = tmp_path / "local"
    samples = _local_campaign_watching_sockets(camp, local)
    seen = set().union(*samples)
    tcp = {s for s in seen if s[0] == "tcp"}
    assert len({pid for _, pid, _, _ in tcp}) >= 3, seen  # the scheduler's and both workers' at least
    assert {ip for _, _, ip, _ in tcp} <= {"127.0.0.1", "::1"}, tcp
    # the runs' DDS: every RTPS reader port of a domain the runs took bound to loopback only
    # (config/dds/fastdds_loopback.xml)
    domains = {json.loads(f.read_text())["campaign"]["domain_id"] for f in local.glob("*/metrics.json")}
    judged = [_rtps_readers_outside_loopback(sample, domains) for sample in samples]  # (each sample on its own)
    readers, outside = (set().union(*(j[i] for j in judged)) for i in (0, 1))
    assert readers and not outside, (domains, readers, outside)

    port = free_port()
    tls = [
        "--tls-ca-file",
        str(tls_dir / "ca.pem"),
        "--tls-cert",
        str(tls_dir / "cert.pem"),
        "--tls-key",
        str(tls_dir / "key.pem"),
    ]
    log = open(tmp_path / "cluster.log", "w")
    procs = [
        _start(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_scheduler",
                "--protocol",
                "tls",
                "--host",
                "127.0.0.1",
                "--port",
                str(port),
                "--no-dashboard",
                *tls,
            ],
            log,
        )
    ]
    try:
        from distributed import Client

        address = f"tls://127.0.0.1:{port}"
        procs += [
            _start(
                [
                    sys.executable,
                    "-m",
                    "distributed.cli.dask_worker",
                    address,
                    "--nworkers",
                    "1",
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--no-nanny",
                    *tls,
                ],
                log,
            )
            for _ in range(2)
        ]
        with Client(address, security=security_of(tls_dir), timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
            workers = set(c.scheduler_info()["workers"])
        assert all(w.startswith("tls://127.0.0.1:") for w in workers), workers
        remote = tmp_path / "remote"
        p = _campaign_cli(camp, "--out", remote, "--scheduler", address, "--tls-dir", tls_dir, "--quiet")
        assert p.returncode == 0, p.stderr[-3000:]
        assert T1.read_results_csv(remote / "results.csv") == T1.read_results_csv(local / "results.csv")

        stranger = tmp_path / "stranger"
        make_tls_dir(stranger)
        for args, why in [
            (["--tls-dir", stranger], "TLS certificate does not match"),
            ([], "(a tls:// scheduler? then --scheduler tls://... --tls-dir DIR)"),
        ]:
            out = tmp_path / "refused"
            plain = address.replace("tls://", "tcp://")
            p = _campaign_cli(camp, "--out", out, "--scheduler", address if args else plain, *args, "--quiet")
            assert p.returncode == 1, p.stderr
            (line,) = [ln for ln in p.stderr.splitlines() if ln.startswith("campaign:")]
            assert why in line and line.endswith("nothing run") and "Traceback" not in p.stderr, p.stderr
            assert not out.exists()  # (the folder it would have made is gone again)
    finally:
        _stop(procs)
        log.close()


def _readme_block() -> list:
    text = (ROOT / "docs" / "campaigns.md").read_text()
    section = text[text.index("## Campaigns on several hosts") :].split("\n## ", 1)[0]
    block = re.search(r"\*\*Two hosts\*\*.*?```bash\n(.*?)```", section, re.S).group(1)
    return [ln for ln in block.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]


def test_the_guides_two_host_section_works_on_this_host(tmp_path):
    """Every line of the guide's two-host block, in order, on this host: `alpha` and `beta` are
    127.0.0.1, the ports free ones, the home folder a temporary one, the campaign the tiny one. The
    scheduler and each worker are shells of their own (kept running); the clone and the copy to
    beta have nothing to do on one host; the tunnel is checked as what it needs: the dashboard
    answers on the scheduler's loopback and listens nowhere else."""
    camp = write_tiny_campaign(tmp_path)
    port, dash = free_port(), free_port()
    home = tmp_path / "home"
    home.mkdir()
    env = dict(ENV, HOME=str(home))

    def local(line: str) -> str:
        line = re.sub(r"\balpha:8786\b", f"127.0.0.1:{port}", line)
        line = line.replace("--port 8786", f"--port {port}").replace("127.0.0.1:8787", f"127.0.0.1:{dash}")
        line = line.replace("config/campaigns/rho_tradeoff.yaml", f"{camp} --out {tmp_path / 'out'} --quiet")
        return line

    shells, tls_line, log = [], "", open(tmp_path / "shells.log", "w")
    try:
        for line in _readme_block():
            words = shlex.split(line)
            if line.startswith("git clone") or words[0] == "scp":
                continue  # (this repository, set up; one host)
            if line.startswith("TLS="):
                tls_line = local(line)
                continue
            if words[0] == "ssh":  # beta's folder (one host: the same one), and the tunnel (checked below)
                continue
            cmd = local(line)
            if "dask scheduler " in cmd or "dask worker " in cmd:
                shells.append(
                    subprocess.Popen(
                        ["bash", "-c", f"{tls_line}\n{cmd}"],
                        cwd=ROOT,
                        env=env,
                        stdout=log,
                        stderr=subprocess.STDOUT,
                        start_new_session=True,
                    )
                )
                if "dask worker " in cmd:  # alpha's and beta's: the same command on one host, twice
                    shells.append(
                        subprocess.Popen(
                            ["bash", "-c", f"{tls_line}\n{cmd}"],
                            cwd=ROOT,
                            env=env,
                            stdout=log,
                            stderr=subprocess.STDOUT,
                            start_new_session=True,
                        )
                    )
                time.sleep(1.0)
                assert all(s.poll() is None for s in shells), (tmp_path / "shells.log").read_text()[-3000:]
                continue
            p = subprocess.run(["bash", "-c", cmd], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
            assert p.returncode == 0, f"{cmd}\n{p.stderr[-3000:]}\n{(tmp_path / 'shells.log').read_text()[-3000:]}"
        assert len(shells) == 3
        assert len((tmp_path / "out" / "results.csv").read_text().splitlines()) == 5  # the header and 4 runs
        with urllib.request.urlopen(f"http://127.0.0.1:{dash}/status", timeout=30) as page:
            assert page.status == 200
        pids = set().union(*(_family(s.pid) for s in shells))
        listening = {(ip, p) for kind, _, ip, p in _sockets_of(pids) if kind == "tcp"}
        assert {ip for ip, p in listening if p == dash} == {"127.0.0.1"}, listening  # what the tunnel reaches
        assert any(p == port for _, p in listening), listening
        # only the ports asked for: outside loopback, nothing but TLS (the scheduler's port and the
        # workers' and nannies' own, each logged as tls://...); no plain HTTP (health, metrics)
        tls_ports = {int(p) for p in re.findall(r"tls://[^\s']+:(\d+)", (tmp_path / "shells.log").read_text())}
        outside = {(ip, p) for ip, p in listening if ip not in ("127.0.0.1", "::1")}
        assert {p for _, p in outside} <= tls_ports, (outside, tls_ports)
    finally:
        _stop(shells)
        log.close()


def test_the_dds_socket_check_flags_a_reader_outside_loopback_and_not_a_send_socket():
    """The CI sample of 2026-12-22: pid 1269's participant on domain 137 reads on 127.0.0.1:41660/41661
    and holds a send socket on 0.0.0.0:41629 (inside domain 136's range): not a reader, nor is a lone
    send socket on the multicast port 41400. The same participant's reader port on 0.0.0.0, or a pair
    of ports outside loopback (unicast or multicast), is."""
    seen = {
        ("udp", 1269, "0.0.0.0", 41629),
        ("udp", 1269, "127.0.0.1", 41660),
        ("udp", 1269, "127.0.0.1", 41661),
        ("udp", 1273, "127.0.0.1", 41410),
        ("udp", 1273, "127.0.0.1", 41411),
    }
    readers, outside = _rtps_readers_outside_loopback(seen, {136, 137})
    assert len(readers) == 4 and outside == set()
    bad = ("udp", 1269, "0.0.0.0", 41661)
    assert _rtps_readers_outside_loopback(seen | {bad}, {136, 137})[1] == {bad}
    for pair in (
        {("udp", 1280, "0.0.0.0", 41412), ("udp", 1280, "0.0.0.0", 41413)},
        {("udp", 1273, "192.0.2.2", 41400), ("udp", 1273, "192.0.2.2", 41401)},
    ):
        assert _rtps_readers_outside_loopback(seen | pair, {136, 137})[1] == pair
    assert _rtps_readers_outside_loopback(seen | {("udp", 1273, "0.0.0.0", 41400)}, {136, 137})[1] == set()

"""/proc sampling of a process tree (peak RSS, CPU per process and per thread, the machine's
other load) and a child run in a sampled session of its own; the labels its processes go by."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

CLK_TCK = os.sysconf("SC_CLK_TCK")

# the bench's own children, each started as ``python -m`` one of these (``_label`` tells them apart)
RING = "usvuav_sim.bench.ring"
CORES = "usvuav_sim.bench.cores"
FLOOR_GRAPH = "usvuav_sim.bench.floor_graph"
CAMPAIGN = "usvuav_sim.bench.campaign"


def read(path: str) -> str:
    """A file's text, "" when it cannot be read (a process that has exited meanwhile)."""
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return ""


def _stat_fields(text: str) -> list:
    """Fields of /proc/<pid>/stat after the comm (which may hold spaces and parentheses)."""
    return text[text.rfind(")") + 2 :].split() if text else []


def _label(pid: int) -> str:
    from usvuav_sim.run.node_list import MODULES

    argv = read(f"/proc/{pid}/cmdline").split("\0")
    modules = {m: n for n, m in MODULES.items()}
    if "-m" in argv:
        i = argv.index("-m")
        mod = argv[i + 1] if i + 1 < len(argv) else ""
        if mod == "cProfile" and "-m" in argv[i + 1 :]:  # profiled: the module after cProfile's -m
            j = argv.index("-m", i + 1)
            mod = argv[j + 1] if j + 1 < len(argv) else ""
        if mod in modules:
            return modules[mod]
        if mod == FLOOR_GRAPH:
            return "graph_" + argv[argv.index("--node") + 1] if "--node" in argv else "graph_trace"
        if mod == RING:
            return "ring" + argv[argv.index("--node") + 1] if "--node" in argv else "ring_one_process"
        if mod == CORES:
            return "cores"
        return mod.rsplit(".", 1)[-1] or "python"
    if len(argv) > 2 and argv[1] == "-c" and "spawn_main" in argv[2]:
        return "mp_child"  # a multiprocessing child: a Dask worker, a bag writer
    if argv and Path(argv[0]).name.startswith("python") and len(argv) > 1 and argv[1]:
        return Path(argv[1]).name  # a script, e.g. the launcher's `fastdds shm clean`
    return Path(argv[0]).name if argv and argv[0] else f"pid{pid}"


class ProcSampler(threading.Thread):
    """Samples a process tree: peak RSS (VmHWM), CPU time per process and per thread."""

    def __init__(self, root_pids, interval: float = 0.25):
        super().__init__(daemon=True)
        self.roots = [root_pids] if isinstance(root_pids, int) else list(root_pids)
        self.interval = interval
        self.procs: dict = {}  # pid -> {label, hwm_kb, cpu_ticks, threads: {tid: (comm, ticks)}}
        self.timeline: list = []  # (unix time, {pid: (cpu ticks, main-thread ticks)}, machine busy ticks)
        self._stop_evt = threading.Event()

    def _tree(self) -> list:
        children: dict = {}
        for d in os.listdir("/proc"):
            if d.isdigit():
                f = _stat_fields(read(f"/proc/{d}/stat"))
                if len(f) > 1:
                    children.setdefault(int(f[1]), []).append(int(d))
        out, todo = [], list(self.roots)
        while todo:
            p = todo.pop()
            out.append(p)
            todo.extend(children.get(p, []))
        return out

    def sample(self) -> None:
        now = time.time()
        snap = {}
        for pid in self._tree():
            status = read(f"/proc/{pid}/status")
            m = re.search(r"^VmHWM:\s+(\d+) kB", status, re.M)
            rss = re.search(r"^VmRSS:\s+(\d+) kB", status, re.M)
            f = _stat_fields(read(f"/proc/{pid}/stat"))
            if not m or len(f) < 13:
                continue
            rec = self.procs.get(pid)
            cmdline = read(f"/proc/{pid}/cmdline")
            if rec is None:
                rec = self.procs[pid] = {
                    "label": _label(pid),
                    "cmdline": cmdline,
                    "hwm_kb": 0,
                    "cpu_ticks": 0,
                    "threads": {},
                }
            elif cmdline != rec["cmdline"]:  # first seen between fork and exec (its parent's cmdline), or re-exec
                rec["label"], rec["cmdline"] = _label(pid), cmdline
            rec["hwm_kb"] = max(rec["hwm_kb"], int(m.group(1)))
            rec["cpu_ticks"] = max(rec["cpu_ticks"], int(f[11]) + int(f[12]))
            try:
                tids = os.listdir(f"/proc/{pid}/task")
            except OSError:
                tids = []
            for tid in tids:
                t = read(f"/proc/{pid}/task/{tid}/stat")
                tf = _stat_fields(t)
                if len(tf) < 13:
                    continue
                comm = t[t.find("(") + 1 : t.rfind(")")]
                prev = rec["threads"].get(tid, (comm, 0))[1]
                rec["threads"][tid] = (comm, max(prev, int(tf[11]) + int(tf[12])))
            snap[pid] = (rec["cpu_ticks"], rec["threads"].get(str(pid), ("", 0))[1], int(rss.group(1)) if rss else 0)
        self.timeline.append((now, snap, machine_busy_ticks()))

    def run(self) -> None:
        while not self._stop_evt.wait(self.interval):
            self.sample()

    def stop(self) -> None:
        self._stop_evt.set()
        self.join(timeout=5)

    def window(self, t0: float, t1: float) -> dict:
        """CPU seconds per process label between unix times t0 and t1 (nearest samples outside
        the window), the cores they kept busy, and the cores every other process on the
        machine kept busy meanwhile (load that is not ours)."""
        before = [e for e in self.timeline if e[0] <= t0] or self.timeline[:1]
        after = [e for e in self.timeline if e[0] >= t1] or self.timeline[-1:]
        if not before or not after:
            return {}
        (ta, a, busy_a), (tb, _, busy_b) = before[-1], after[0]
        span = max(tb - ta, 1e-9)
        inside = [e[1] for e in self.timeline if ta <= e[0] <= tb]
        last = {}  # pid -> its last snapshot in the window (a process that exited is in no later one)
        for sn in inside:
            last.update(sn)
        out, total = {}, 0.0
        for pid, (tk, main, _) in last.items():
            tk0, main0, _ = a.get(pid, (0, 0, 0))  # a process started in the window started from 0
            label = self.procs[pid]["label"]
            out[label] = {
                "cpu_s": round((tk - tk0) / CLK_TCK, 2),
                "main_thread_cpu_s": round((main - main0) / CLK_TCK, 2),
                "peak_rss_mb": round(max(sn.get(pid, (0, 0, 0))[2] for sn in inside) / 1024, 1),
            }
            total += (tk - tk0) / CLK_TCK
        return {
            "span_s": round(span, 2),
            "processes": out,
            "cores_busy": round(total / span, 2),
            "other_load_cores": round(max(0.0, (busy_b - busy_a) / CLK_TCK - total) / span, 2),
        }

    def summary(self, steps: int | None = None) -> dict:
        """{label: {peak_rss_mb, cpu_s, cpu_ms_per_step, main_thread_cpu_s, other_threads_cpu_s, threads}}"""
        out = {}
        for pid, r in sorted(self.procs.items()):
            label = r["label"]
            while label in out:
                label += "'"
            main = sum(tk for tid, (c, tk) in r["threads"].items() if int(tid) == pid) / CLK_TCK
            groups: dict = {}
            for tid, (comm, tk) in r["threads"].items():
                key = "main" if int(tid) == pid else re.sub(r"[\d.]+$", "", comm) or comm
                groups[key] = groups.get(key, 0.0) + tk / CLK_TCK
            cpu = r["cpu_ticks"] / CLK_TCK
            out[label] = {
                "pid": pid,
                "peak_rss_mb": round(r["hwm_kb"] / 1024, 1),
                "cpu_s": round(cpu, 2),
                "main_thread_cpu_s": round(main, 2),
                "other_threads_cpu_s": round(max(0.0, cpu - main), 2),
                "threads_cpu_s": {k: round(v, 2) for k, v in sorted(groups.items(), key=lambda kv: -kv[1]) if v > 0},
            }
            if steps:
                out[label]["cpu_ms_per_step"] = round(1000 * cpu / steps, 3)
        return out


def machine_busy_ticks() -> int:
    """Non-idle CPU ticks of the whole machine since boot (/proc/stat)."""
    f = read("/proc/stat").split("\n", 1)[0].split()[1:]
    v = [int(x) for x in f] + [0] * 7
    return v[0] + v[1] + v[2] + v[5] + v[6]  # user nice system irq softirq (guest is in user; not steal)


def run_tree(cmd: list, env: dict, timeout: float, stdout=None, stderr=None, interval: float = 0.25) -> dict:
    """Run ``cmd`` in a new session, sample its process tree, bound its wall time.

    Returns {returncode, wall_s, sampler, rusage (of the direct child, exact)}."""
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, env=env, stdout=stdout, stderr=stderr, start_new_session=True)
    s = ProcSampler(p.pid, interval)
    s.sample()
    s.start()
    rc, ru = None, None
    try:
        deadline = t0 + timeout
        stage = 0
        while True:
            pid, status, ru_ = os.wait4(p.pid, os.WNOHANG)
            if pid == p.pid:
                rc, ru = os.waitstatus_to_exitcode(status), ru_
                p.returncode = rc
                break
            now = time.monotonic()
            if now > deadline and stage == 0:  # over time: stop it the way Ctrl-C would, then kill
                print(f"bench: {cmd[2:4]} over {timeout:g} s: stopping it", file=sys.stderr)
                os.killpg(p.pid, signal.SIGINT)
                deadline, stage = now + 30.0, 1
            elif now > deadline and stage == 1:
                os.killpg(p.pid, signal.SIGKILL)
                deadline, stage = now + 1e9, 2
            time.sleep(0.05)
    except KeyboardInterrupt:
        os.killpg(p.pid, signal.SIGINT)
        p.wait(timeout=30)
        raise
    finally:
        s.stop()
    whole = s.window(s.timeline[0][0], s.timeline[-1][0]) if s.timeline else {}
    return {
        "returncode": rc,
        "wall_s": time.monotonic() - t0,
        "sampler": s,
        "rusage": ru,
        "other_load_cores": whole.get("other_load_cores"),
    }


def sampled_wait(procs: list, timeout: float) -> ProcSampler:
    """Sample the trees of the started processes ``procs`` until each has exited (killed after
    ``timeout`` s of waiting for it); the sampler, stopped."""
    s = ProcSampler([p.pid for p in procs])
    s.sample()
    s.start()
    for p in procs:
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    s.stop()
    return s

"""The child-process bag writer: what it is handed is in the bag, also when its parent dies."""

import os
import select
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from rosbags.highlevel import AnyReader

from usvuav_msgs_py import cdr
from usvuav_sim.bag.writer import BagWriter, BagWriterProcess

TOPICS = {"/usv/pose": "geometry_msgs/msg/PoseStamped", "/clock": "rosgraph_msgs/msg/Clock"}


def _messages(n):
    for k in range(n):
        t = k * 100_000_000
        yield "/clock", t, cdr.encode_clock(t)
        yield "/usv/pose", t, cdr.encode(t, "map", (float(k), 2.0, 0.0, 0.0, 0.0, 0.0, 1.0))


def _read(path):
    with AnyReader([path]) as r:
        return [(c.topic, t, bytes(raw)) for c, t, raw in r.messages()]


def _sorted(msgs):
    return sorted(msgs, key=lambda m: (m[1], m[0]))


def test_child_writer_equals_in_process_writer(tmp_path):
    msgs = list(_messages(3000))  # several flushes
    for cls, name in ((BagWriter, "a"), (BagWriterProcess, "b")):
        w = cls(tmp_path / name, TOPICS)
        for m in msgs:
            w.write(*m)
        w.close()
        assert w.count == len(msgs)
    assert _sorted(_read(tmp_path / "a")) == _sorted(msgs)
    assert _sorted(_read(tmp_path / "b")) == _sorted(msgs)


def test_parent_killed_bag_still_closed(tmp_path):
    """SIGKILL of the parent: the child reads to the end of its input and closes the bag,
    with every message the parent had flushed to it."""
    bag = tmp_path / "bag"
    script = textwrap.dedent(f"""
        import sys, time
        from tests_helper_msgs import messages
        from usvuav_sim.bag.writer import BagWriterProcess
        w = BagWriterProcess({str(bag)!r}, {TOPICS!r})
        for m in messages(2000):
            w.write(*m)
        w._flush()
        print(w.proc.pid, flush=True)
        time.sleep(60)
    """)
    helper = tmp_path / "tests_helper_msgs.py"
    helper.write_text(
        textwrap.dedent("""
        from usvuav_msgs_py import cdr
        def messages(n):
            for k in range(n):
                t = k * 100_000_000
                yield "/clock", t, cdr.encode_clock(t)
                yield "/usv/pose", t, cdr.encode(t, "map", (float(k), 2.0, 0.0, 0.0, 0.0, 0.0, 1.0))
    """)
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=env)
    child = None
    try:
        assert select.select([p.stdout], [], [], 60)[0], "the parent did not start"
        child = int(p.stdout.readline())
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=10)
        deadline = time.monotonic() + 30
        while _alive(child) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _alive(child), "the writer did not end after its parent died"
        assert _sorted(_read(bag)) == _sorted(_messages(2000))
    finally:
        if p.poll() is None:
            p.kill()
        if child is not None and _alive(child):
            os.kill(child, signal.SIGKILL)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (exited, not yet reaped by init) counts as ended
    with open(f"/proc/{pid}/stat") as f:
        return f.read().split(")")[-1].split()[0] != "Z"


def test_child_that_cannot_open_the_bag_is_reported(tmp_path):
    (tmp_path / "bag").mkdir()  # rosbags refuses an existing folder
    w = BagWriterProcess(tmp_path / "bag", TOPICS)
    with pytest.raises(RuntimeError, match="exited with code 1"):
        w.ready(timeout_s=60)
    with pytest.raises(RuntimeError, match="exited with code 1"):
        for m in _messages(2000):  # the first flush finds the pipe closed
            w.write(*m)
    with pytest.raises(RuntimeError, match="exited with code 1"):
        w.close()
    assert w.proc.poll() == 1


def test_ready_once_the_bag_is_open(tmp_path):
    w = BagWriterProcess(tmp_path / "bag", TOPICS)
    assert w.ready(timeout_s=60)
    w.close()
    assert _read(tmp_path / "bag") == []


def test_a_hung_child_is_killed_not_waited_for(tmp_path):
    """A child that stops taking its input (SIGSTOP here) makes the writer raise within
    stall_timeout_s instead of blocking the loop for ever."""
    w = BagWriterProcess(tmp_path / "bag", TOPICS, stall_timeout_s=1.0)
    assert w.ready(timeout_s=60)
    os.kill(w.proc.pid, signal.SIGSTOP)
    t0 = time.monotonic()
    with pytest.raises(RuntimeError, match="took nothing for 1.0 s"):
        for m in _messages(20000):  # far more than the pipe holds
            w.write(*m)
    assert time.monotonic() - t0 < 30
    with pytest.raises(RuntimeError):
        w.close()
    assert w.proc.poll() is not None  # killed, and reaped

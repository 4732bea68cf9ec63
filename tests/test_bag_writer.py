"""The child-process bag writer: what it is handed is in the bag, also when its parent dies."""
import os
import signal
import subprocess
import sys
import textwrap
import time

from rosbags.highlevel import AnyReader

from usvuav_msgs_py import cdr
from usvuav_sim.bag_writer import FLUSH_BYTES, BagWriter, BagWriterProcess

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
        from usvuav_sim.bag_writer import BagWriterProcess
        w = BagWriterProcess({str(bag)!r}, {TOPICS!r})
        n = 0
        for m in messages(2000):
            w.write(*m)
            n += 1
        w._flush()
        print(n, flush=True)
        time.sleep(60)
    """)
    helper = tmp_path / "tests_helper_msgs.py"
    helper.write_text(textwrap.dedent("""
        from usvuav_msgs_py import cdr
        def messages(n):
            for k in range(n):
                t = k * 100_000_000
                yield "/clock", t, cdr.encode_clock(t)
                yield "/usv/pose", t, cdr.encode(t, "map", (float(k), 2.0, 0.0, 0.0, 0.0, 0.0, 1.0))
    """))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=env)
    try:
        n = int(p.stdout.readline())
        assert n * 40 > FLUSH_BYTES  # the messages went through the pipe, not only a buffer
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=10)
        deadline = time.monotonic() + 30
        while not (bag / "metadata.yaml").exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(0.5)
        assert _sorted(_read(bag)) == _sorted(_messages(2000))
    finally:
        if p.poll() is None:
            p.kill()

"""`usvuav-bag reindex`: a bag its writer did not close (SIGKILL) made whole, every record that reached
the disk kept; the writer's chunks on the disk every flush_every_s of log time."""

import os
import shutil
import signal
import subprocess
import sys
import textwrap

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rosbags.highlevel import AnyReader
from test_bag_writer import TOPICS, _messages

from usvuav_sim.bag import reindex as R
from usvuav_sim.bag.info import BagError
from usvuav_sim.bag.writer import BagWriter


def _read(bag):
    with AnyReader([bag]) as r:
        return [(c.topic, t, bytes(raw)) for c, t, raw in r.messages()]


def _file_order(bag):
    """The messages in the order they were written (rosbags' reader sorts by log time; ours interleave
    two topics at one stamp in write order, which is the file order)."""
    recs, unread = R.read_through(R.mcap_file(bag))
    assert unread == 0
    topic = {r.id: r.topic for r in recs if type(r).__name__ == "Channel"}
    return [(topic[r.channel_id], r.log_time, bytes(r.data)) for r in recs if type(r).__name__ == "Message"]


@pytest.fixture(scope="module")
def closed_bag(tmp_path_factory):
    """A closed bag of 400 steps in chunks of 2 s of log time (20 chunks)."""
    bag = tmp_path_factory.mktemp("closed") / "bag"
    w = BagWriter(bag, TOPICS, flush_every_s=2.0)
    for m in _messages(400):
        w.write(*m)
    w.close()
    return bag


def _cut(closed_bag, tmp_path, at: int):
    """A copy of ``closed_bag`` as a killed writer leaves it: no metadata.yaml, the MCAP file cut at ``at``."""
    bag = tmp_path / "bag"
    shutil.rmtree(bag, ignore_errors=True)
    bag.mkdir()
    data = (closed_bag / "bag.mcap").read_bytes()
    (bag / "bag.mcap").write_bytes(data[:at])
    return bag


def test_a_whole_bag_reads_through_to_every_message(closed_bag, tmp_path):
    everything = _file_order(closed_bag)
    assert len(everything) == 800 and R.is_whole(closed_bag)
    bag = _cut(closed_bag, tmp_path, (closed_bag / "bag.mcap").stat().st_size)  # whole file, metadata lost
    assert not R.is_whole(bag)
    r = R.reindex(bag)
    assert r["messages"] == 800 and r["unread_bytes"] == 0 and R.is_whole(bag)
    assert _file_order(bag) == everything and _read(bag) == _read(closed_bag)


@settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(frac=st.floats(0.0, 1.0))
def test_a_file_cut_anywhere_gives_back_every_message_before_the_cut(closed_bag, tmp_path, frac):
    """Property: cut at any byte, the reindexed bag holds exactly the messages whose record lies wholly
    before the cut, in order (a prefix of the whole bag's), with their bytes and log times."""
    data = (closed_bag / "bag.mcap").read_bytes()
    at = 8 + int(frac * (len(data) - 8))
    everything = _file_order(closed_bag)
    # where each message record ends in the file: its bytes are unique (the pose carries k, the clock t)
    ends, pos = [], 0
    for _, _, raw in everything:
        pos = data.index(raw, pos) + len(raw)
        ends.append(pos)
    expect = everything[: sum(e <= at for e in ends)]
    bag = _cut(closed_bag, tmp_path, at)
    r = R.reindex(bag)
    assert r["messages"] == len(expect) and _file_order(bag) == expect


def test_a_killed_writer_loses_at_most_its_open_chunk(tmp_path):
    """A BagWriter killed (SIGKILL) right after its 1000th step: what it had flushed (every 5 s of log
    time, i.e. every 50 steps, the last at step 950) is all back after the reindex."""
    script = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {str(os.path.dirname(__file__))!r})
        from test_bag_writer import TOPICS, _messages
        from usvuav_sim.bag.writer import BagWriter
        w = BagWriter({str(tmp_path / "bag")!r}, TOPICS, flush_every_s=5.0)
        for m in _messages(1000):
            w.write(*m)
        os.kill(os.getpid(), signal.SIGKILL)
        """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == -signal.SIGKILL, p.stderr
    bag = tmp_path / "bag"
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(BagError, match=r"end magic is invalid; its recorder did not close it: `usvuav-bag reindex`"):
        from usvuav_sim.bag.info import open_reader

        open_reader(bag)
    r = R.reindex(bag)
    # the flush comes with the first message 5 s after the last one: /clock of steps 50, 100, ..., 950
    assert r["messages"] == 2 * 950 + 1 and r["end_ns"] == 950 * 100_000_000
    assert _file_order(bag) == list(_messages(1000))[:1901]


def test_the_command_line(closed_bag, tmp_path):
    bag = _cut(closed_bag, tmp_path, (closed_bag / "bag.mcap").stat().st_size - 1000)
    cli = [sys.executable, "-m", "usvuav_sim.bag.cli"]
    p = subprocess.run([*cli, "reindex", str(bag)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "reindexed, 800 messages of 2 topics" in p.stderr  # only the summary was cut
    p = subprocess.run([*cli, "reindex", str(bag)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "already whole (closed by its recorder, or reindexed), nothing to do" in p.stderr
    (tmp_path / "empty").mkdir()
    p = subprocess.run([*cli, "reindex", str(tmp_path / "empty")], capture_output=True, text=True, timeout=60)
    assert (
        p.returncode == 2
        and p.stderr.strip()
        == f"usvuav-bag: {tmp_path / 'empty'}: 0 .mcap files, reindex takes a bag of one (a sqlite3 bag needs none)"
    )

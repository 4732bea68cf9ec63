"""Writing the run's bag: the rosbags MCAP writer, in this process or in a child process.

`BagWriter` writes serialized messages to a rosbag2 MCAP bag (message definitions
embedded, so Foxglove and PlotJuggler decode the topics). It costs about 15 us of
Python per message; `BagWriterProcess` has the same interface but hands the
messages, framed, through a pipe to a child process (``python -m
usvuav_sim.bag.writer``) that runs the `BagWriter`, so the writing is done on
another core, off the loop's critical path (the single-process mode uses it).

The child is in its own session: Ctrl-C in the terminal does not reach it. It
writes until its input ends (the parent closed it, or died) and then closes the
bag, so what was handed over is in the bag even when the parent is killed. It
says ``ready`` on its stdout once the bag is open (`BagWriterProcess.ready`), and a
child that died makes the parent's next write or `close` raise, with its exit code.
"""

from __future__ import annotations

import json
import os
import select
import struct
import subprocess
import sys
from pathlib import Path

_FRAME = struct.Struct("<HqI")  # topic index, log time (ns), length of the serialized message
FLUSH_BYTES = 1 << 15
PIPE_CHUNK = 4096  # PIPE_BUF: a pipe select() calls writable takes this much without blocking


class BagWriter:
    """rosbag2 (MCAP storage) writer of raw CDR messages.

    rosbags keeps the open chunk (up to 1 MiB, about 40 s of a paper mission) in memory; every
    ``flush_every_s`` of log time (sim time: the same seed gives the same file) the chunk is closed and
    written to the disk, so a writer killed without closing (SIGKILL) loses at most that much: the rest
    is recovered by `bag.reindex` (0: rosbags' own 1 MiB chunks)."""

    def __init__(self, path: Path, topic_types: dict, flush_every_s: float = 0.0):
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore

        self.path = Path(path)
        self.writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        store = get_typestore(Stores.ROS2_JAZZY)
        self.connections = {t: self.writer.add_connection(t, ty, typestore=store) for t, ty in topic_types.items()}
        self.count = 0
        self.closed = False
        self.flush_every_ns = int(flush_every_s * 1e9)
        self.flushed_ns = 0  # log time of the last flush

    def ready(self, timeout_s: float = 0.0) -> bool:
        """`BagWriterProcess.ready`'s interface: this writer has the bag open once it exists."""
        return True

    def write(self, topic: str, t_ns: int, data: bytes) -> None:
        self.writer.write(self.connections[topic], t_ns, data)
        self.count += 1
        if self.flush_every_ns and t_ns - self.flushed_ns >= self.flush_every_ns:
            self.flushed_ns = t_ns
            self.flush()

    def flush(self) -> None:
        """The open chunk closed and on the disk (in the OS's hands: it outlives this process)."""
        storage = self.writer.storage  # rosbags' McapWriter (pinned version: tests/test_bag_reindex.py)
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.writer.close()


class BagWriterProcess:
    """`BagWriter`'s interface; the writing happens in a child process."""

    def __init__(
        self,
        path: Path,
        topic_types: dict,
        flush_every_s: float = 0.0,
        close_timeout_s: float = 120.0,
        stall_timeout_s: float = 30.0,
    ):
        self.path = Path(path)
        self.index = {t: i for i, t in enumerate(topic_types)}
        self.count = 0
        self.closed = False
        self.close_timeout_s = close_timeout_s
        self.stall_timeout_s = stall_timeout_s  # a child that takes nothing for this long has hung
        self._buf = bytearray()
        self._ready = False
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                __spec__.name,
                str(self.path),
                json.dumps(list(topic_types.items())),
                repr(float(flush_every_s)),
            ],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            start_new_session=True,
            bufsize=0,
        )

    def _died(self) -> RuntimeError:
        try:
            code = self.proc.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            code = None
        return RuntimeError(f"the bag writer for {self.path} exited with code {code} (its error is on stderr)")

    def ready(self, timeout_s: float = 0.0) -> bool:
        """True once the child has the bag open; raises if it died before that."""
        if not self._ready:
            if select.select([self.proc.stdout], [], [], timeout_s)[0]:
                if self.proc.stdout.readline().strip() != b"ready":
                    raise self._died()
                self._ready = True
        return self._ready

    def write(self, topic: str, t_ns: int, data: bytes) -> None:
        buf = self._buf
        buf += _FRAME.pack(self.index[topic], t_ns, len(data))
        buf += data
        self.count += 1
        if len(buf) >= FLUSH_BYTES:
            self._flush()

    def _flush(self) -> None:
        """Hand the buffer to the child; raises if it died, or took nothing for stall_timeout_s."""
        if not self._buf:
            return
        fd = self.proc.stdin.fileno()
        view = memoryview(self._buf)
        while view:
            if not select.select([], [fd], [], self.stall_timeout_s)[1]:
                self.proc.kill()
                raise RuntimeError(
                    f"the bag writer for {self.path} took nothing for {self.stall_timeout_s} s: "
                    "killed (the bag is not closed)"
                )
            try:
                view = view[os.write(fd, view[:PIPE_CHUNK]) :]
            except BrokenPipeError:
                raise self._died() from None
        self._buf = bytearray()

    def close(self) -> None:
        """Hand over what is buffered, end the input and wait for the child to close the bag."""
        if self.closed:
            return
        self.closed = True
        try:
            self._flush()
        finally:
            try:
                self.proc.stdin.close()
            except BrokenPipeError:
                pass
            try:
                code = self.proc.wait(timeout=self.close_timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                raise RuntimeError(
                    f"the bag writer for {self.path} did not finish within {self.close_timeout_s} s"
                ) from None
            finally:
                self.proc.stdout.close()
        if code != 0:
            raise RuntimeError(f"the bag writer for {self.path} exited with code {code}")


def _read_exact(stream, n: int) -> bytes | None:
    data = stream.read(n)
    return data if len(data) == n else None


def main(argv=None) -> int:
    """Child: frames from stdin into the bag at argv[0] with the topics of argv[1] (JSON pairs), its
    chunks flushed every argv[2] s of log time."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when the input ends
    argv = sys.argv[1:] if argv is None else argv
    path, topics = Path(argv[0]), json.loads(argv[1])
    names = [t for t, _ in topics]
    writer = BagWriter(path, dict(topics), float(argv[2]) if len(argv) > 2 else 0.0)
    sys.stdout.write("ready\n")
    sys.stdout.flush()
    stream = sys.stdin.buffer
    try:
        while True:
            head = _read_exact(stream, _FRAME.size)
            if head is None:
                break
            i, t_ns, n = _FRAME.unpack(head)
            data = _read_exact(stream, n)
            if data is None:
                print(f"bag_writer: input ended inside a message of {names[i]}; it is not written", file=sys.stderr)
                break
            writer.write(names[i], t_ns, data)
    finally:
        writer.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

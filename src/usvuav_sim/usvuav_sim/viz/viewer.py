"""A minimal Foxglove WebSocket viewer (client), for the benchmark's ``viz`` row and the tests:
what the Foxglove app does on a connection, without drawing.

It speaks the Foxglove WebSocket protocol (subprotocol ``foxglove.sdk.v1``): JSON ``serverInfo``
and ``advertise`` from the server, ``subscribe`` from the client, binary message data (op 1:
uint32 subscription id, uint64 log time, payload) and time (op 2: uint64).
"""

from __future__ import annotations

import json
import socket
import struct
import threading
import time
from contextlib import ExitStack

SUBPROTOCOL = "foxglove.sdk.v1"
OP_MESSAGE_DATA, OP_TIME = 1, 2


class Viewer:
    """Connects to ``ws://host:port`` (retrying until ``timeout_s``), keeps the advertised
    channels, subscribes, and collects message data by topic (``keep=False``: counts only)
    and the server's time."""

    def __init__(
        self,
        port: int,
        host: str = "127.0.0.1",
        timeout_s: float = 60.0,
        keep: bool = True,
        subscribe_all: bool = False,
    ):
        from websockets.sync.client import connect
        from websockets.typing import Subprotocol

        deadline = time.monotonic() + timeout_s
        self._stack = ExitStack()
        while True:
            try:
                self.ws = self._stack.enter_context(
                    connect(
                        f"ws://{host}:{port}", subprotocols=[Subprotocol(SUBPROTOCOL)], open_timeout=5, max_size=None
                    )
                )
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)
        self.keep = keep
        self.subscribe_all = subscribe_all  # subscribe to every channel as its advertisement comes
        self.channels: dict = {}  # id -> channel advertisement
        self.server_info = None
        self.subs: dict = {}  # subscription id -> topic
        self.messages: dict = {}  # topic -> [(log time, payload)] (keep=True)
        self.counts: dict = {}  # topic -> messages received
        self.times: list = []
        self.closed = False  # the server closed the connection

    def topic_ids(self) -> dict:
        return {c["topic"]: i for i, c in self.channels.items()}

    def pump(self, timeout_s: float) -> bool:
        """Take one frame; False on timeout or once the server closed the connection."""
        from websockets.exceptions import ConnectionClosed

        try:
            frame = self.ws.recv(timeout=timeout_s)
        except TimeoutError:
            return False
        except ConnectionClosed:
            self.closed = True
            return False
        if isinstance(frame, str):
            msg = json.loads(frame)
            if msg["op"] == "serverInfo":
                self.server_info = msg
            elif msg["op"] == "advertise":
                self.channels.update({c["id"]: c for c in msg["channels"]})
                if self.subscribe_all:  # (the advertisements may take several frames)
                    taken = set(self.subs.values())
                    new = sorted({c["topic"] for c in msg["channels"]} - taken)
                    if new:
                        self.subscribe(new)
            elif msg["op"] == "unadvertise":
                for i in msg["channelIds"]:
                    self.channels.pop(i, None)
        elif frame[0] == OP_MESSAGE_DATA:
            sub, t = struct.unpack_from("<IQ", frame, 1)
            topic = self.subs[sub]
            self.counts[topic] = self.counts.get(topic, 0) + 1
            if self.keep:
                self.messages.setdefault(topic, []).append((t, bytes(frame[13:])))
        elif frame[0] == OP_TIME:
            self.times.append(struct.unpack_from("<Q", frame, 1)[0])
        return True

    def wait_for_topics(self, topics, timeout_s: float = 60.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not set(topics) <= set(self.topic_ids()):
            if time.monotonic() > deadline:
                raise TimeoutError(f"not advertised in {timeout_s} s: {sorted(set(topics) - set(self.topic_ids()))}")
            self.pump(0.5)

    def wait_for_messages(self, topics, timeout_s: float = 60.0) -> None:
        """Read until each of ``topics`` (subscribed) has a message: a served run advertises its
        topics when the server starts, and its first messages come once its nodes step."""
        deadline = time.monotonic() + timeout_s
        while missing := sorted(t for t in topics if not self.counts.get(t)):
            if time.monotonic() > deadline:
                raise TimeoutError(f"no message in {timeout_s} s on {missing}")
            if not self.pump(0.5) and self.closed:
                raise ConnectionError(f"the server closed before a message on {missing}")

    def subscribe(self, topics) -> None:
        ids = self.topic_ids()
        subs = []
        for topic in topics:
            sid = len(self.subs) + 1
            self.subs[sid] = topic
            subs.append({"id": sid, "channelId": ids[topic]})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def read_until_closed(self, timeout_s: float, idle_s: float = 5.0) -> None:
        """Read until the server closes, nothing came for ``idle_s``, or ``timeout_s`` passed."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and self.pump(idle_s):
            pass

    def close(self) -> None:
        self._stack.close()

    def abort(self) -> None:
        """Drop the TCP connection without a closing handshake (a viewer that crashed)."""
        self.ws.socket.shutdown(socket.SHUT_RDWR)
        self.ws.socket.close()


def watch_in_thread(port: int, host: str = "127.0.0.1", timeout_s: float = 600.0) -> tuple:
    """A viewer in a thread that subscribes to every advertised topic and reads (counting) until
    the server goes away: (thread, result dict with ``counts``, ``times`` and ``error``)."""
    result: dict = {"counts": {}, "times": 0, "error": None, "subscribed": 0}

    def watch() -> None:
        try:
            v = Viewer(port, host, timeout_s=min(timeout_s, 120.0), keep=False, subscribe_all=True)
            t_adv = time.monotonic() + 5.0  # the advertisements come in the first frames
            while not v.channels and time.monotonic() < t_adv:
                v.pump(0.5)
            result["subscribed"] = len(v.subs)
            v.read_until_closed(timeout_s)
            result.update(counts=v.counts, times=len(v.times), subscribed=len(v.subs))
            v.close()
        except Exception as e:  # the bench reports it beside its numbers
            result["error"] = f"{type(e).__name__}: {e}"

    th = threading.Thread(target=watch, name="foxglove-viewer", daemon=True)
    th.start()
    return th, result

"""The run's topics on a Foxglove WebSocket server (ROS-free; the bridge node and the replay feed it).

What foxglove_bridge does for a ROS graph, for the bytes we already have:

- one channel per topic, message encoding ``cdr``, schema encoding ``ros2msg`` with the
  rosbag2 concatenated message definition (the text the recorder embeds in the bag);
- each message forwarded as it is, log time = its own sim-time stamp (`cdr.log_time_ns`);
- ``/clock`` drives the server's time (the ``time`` capability): a viewer's clock is sim time;
- latched topics (the planned path, its markers) re-sent when a viewer subscribes, so a viewer
  that connects mid-run still gets them;
- the server (foxglove-sdk, Rust) sends from its own threads with a per-viewer backlog that drops
  the oldest message when a viewer is slow: ``forward`` never waits for a viewer.
"""

from __future__ import annotations

import ipaddress
import socket
import threading
import time

from usvuav_msgs_py import cdr, topics

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
FLUSH_S = 0.5  # [s] what the server gets to send its viewers' queues out before it stops
# the relative names of the topics published once for a whole run (a new viewer gets them)
LATCHED_NAMES = (topics.USV_PATH, topics.GUIDANCE_MARKERS)


def add_viz_arguments(ap) -> None:
    """--viz, --viz-host, --viz-port: the same for run.sh and replay.sh."""
    ap.add_argument("--viz", action="store_true", help="serve the topics live to Foxglove (a WebSocket server)")
    ap.add_argument(
        "--viz-host",
        default=DEFAULT_HOST,
        metavar="H",
        help=f"with --viz: the address to listen on (default {DEFAULT_HOST}: this machine only)",
    )
    ap.add_argument(
        "--viz-port",
        type=int,
        default=DEFAULT_PORT,
        metavar="P",
        help=f"with --viz: the port (default {DEFAULT_PORT}; 0: any free port)",
    )


def check_viz_address(host: str, port: int) -> int:
    """The port to serve on: ``port``, or a free one for 0; ValueError (one line naming the
    option) when the address cannot be listened on."""
    if not 0 <= port <= 65535:
        raise ValueError(f"--viz-port {port}: a port is 0..65535")
    try:
        family, _, _, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
        with socket.socket(family, socket.SOCK_STREAM) as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            s.bind(address)
            return s.getsockname()[1]
    except OSError as e:
        raise ValueError(
            f"--viz-host {host} --viz-port {port}: cannot listen there ({e.strerror or e}); "
            "choose another port (0: any free one)"
        ) from None


def open_wide_warning(host: str) -> str:
    """A warning when others than this machine can reach ``host`` ("" for a loopback address)."""
    try:
        local = host == "localhost" or ipaddress.ip_address(host).is_loopback
    except ValueError:
        local = False
    return (
        ""
        if local
        else (
            f"WARNING: --viz-host {host}: the Foxglove server is open to every host that "
            "can reach this one; anyone there can watch the run (no authentication)"
        )
    )


def message_definition(type_name: str) -> str:
    """The rosbag2 (ros2msg) concatenated definition of ``type_name``, e.g.
    ``geometry_msgs/msg/PoseStamped``: the message's own text, then each type it uses."""
    from rosbags.typesys import Stores, get_typestore

    text, _ = get_typestore(Stores.ROS2_JAZZY).generate_msgdef(type_name, ros_version=2)
    return text


def viewer_url(host: str, port: int) -> str:
    """The address a Foxglove app opens (Open connection -> Foxglove WebSocket)."""
    return f"ws://[{host}]:{port}" if ":" in host else f"ws://{host}:{port}"


class FoxgloveBridge:
    """A Foxglove WebSocket server carrying ``topic_types`` (absolute topic -> ROS type name).

    ``clock_topic``: the topic whose stamps set the server's time; ``latched``: topics whose last
    message a new subscriber gets at once. ``port`` 0 picks a free port (see :attr:`port`).
    """

    def __init__(
        self,
        topic_types: dict,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        clock_topic: str | None = "/clock",
        latched=(),
        name: str = "usvuav",
        backlog: int = 1024,
    ):
        import foxglove
        from foxglove.websocket import Capability

        self.context = foxglove.Context()
        self.types = dict(topic_types)
        self.channels = {
            topic: foxglove.Channel(
                topic,
                message_encoding="cdr",
                context=self.context,
                schema=foxglove.Schema(name=ty, encoding="ros2msg", data=message_definition(ty).encode()),
            )
            for topic, ty in self.types.items()
        }
        self.clock_topic = clock_topic
        self._lock = threading.Lock()
        self.latched = {t: None for t in latched if t in self.channels}  # topic -> (data, log time)
        self._by_channel_id = {ch.id(): topic for topic, ch in self.channels.items()}
        self.server = foxglove.start_server(
            name=name,
            host=host,
            port=port,
            capabilities=[Capability.Time],
            context=self.context,
            server_listener=_Listener(self),
            message_backlog_size=backlog,
        )
        self.host = host

    @property
    def port(self) -> int:
        return self.server.port

    @property
    def url(self) -> str:
        return viewer_url(self.host, self.port)

    def forward(self, topic: str, data: bytes, log_time_ns: int | None = None) -> None:
        """Send one serialized message of ``topic`` to every viewer subscribed to it; its log
        time is its stamp unless given. Unknown topics are ignored."""
        ch = self.channels.get(topic)
        if ch is None:
            return
        t = log_time_ns if log_time_ns is not None else cdr.log_time_ns(self.types[topic], data)
        if topic in self.latched:
            with self._lock:  # (stored and sent together: a new viewer never gets an older one after)
                self.latched[topic] = (data, t)
                ch.log(data, log_time=t)
            return
        if topic == self.clock_topic and t is not None:
            self.server.broadcast_time(t)
        ch.log(data, log_time=t)

    def sender(self, topic: str):
        """``send(data)``: :meth:`forward` for one topic, without its lookups on the way (a bridge
        node's callback: 17 messages a step at hundreds of steps a second); the clock and the
        latched topics go through :meth:`forward`."""
        if topic == self.clock_topic or topic in self.latched:
            return lambda data: self.forward(topic, data)
        log, type_name, stamp = self.channels[topic].base.log, self.types[topic], cdr.log_time_ns

        def send(data: bytes) -> None:
            log(data, stamp(type_name, data), None)  # (foxglove.Channel.log without its type checks)

        return send

    def _on_subscribe(self, channel_id: int) -> None:
        topic = self._by_channel_id.get(channel_id)
        if topic in self.latched:
            with self._lock:
                last = self.latched[topic]
                if last is not None:  # (to every subscriber of it: the others get the same again)
                    self.channels[topic].log(last[0], log_time=last[1])

    def close(self, flush_s: float = FLUSH_S) -> None:
        """Stop the server after ``flush_s``: stopping drops what is still queued for a viewer, so
        the last messages of a run get that long to go out first."""
        time.sleep(flush_s)
        self.server.stop()
        for ch in self.channels.values():
            ch.close()


class _Listener:
    """foxglove.websocket.ServerListener: re-sends a latched topic to a new subscriber."""

    def __init__(self, bridge: FoxgloveBridge):
        self.bridge = bridge

    def on_subscribe(self, client, channel) -> None:
        self.bridge._on_subscribe(channel.id)

    def on_unsubscribe(self, client, channel) -> None:
        pass

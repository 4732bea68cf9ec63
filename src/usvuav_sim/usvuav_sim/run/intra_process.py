"""Intra-process delivery for the single-process mode (what rclcpp calls
``use_intra_process_comms``, which rclpy does not have).

With every node in one process, a message from one node to another need not go
through DDS and back: `in_process(cls, routes, recorder)` gives a subclass of a
node class whose

- publishers on the loop's topics (the topics the recorder records) also hand
  each serialized message to the recorder and to `IntraProcessRoutes`, which
  queues it for the in-process subscribers of that topic;
- raw subscriptions on those topics are served from that queue instead of by a
  DDS subscription (so each message is delivered once, not twice).

The publishers stay on DDS, so `usvuav-topic list/echo/hz` and any other process
see every topic as in the multi-process run; a message goes out on DDS when a
reader outside the process is matched (not into the writer's history for readers
that join later). What differs: the loop's in-process subscriptions do not appear
on the ROS graph, and a message published on a loop topic by another process does
not reach them.

Delivery keeps the semantics the nodes rely on: per topic, in publish order, and
transient-local (a subscriber that registers late first gets the topic's history,
kept per topic (all its writers together) up to the QoS depth: the guidance publishes its first reference in its constructor,
before the controllers exist). Callbacks run from `IntraProcessRoutes.drain`,
called by the single-process loop beside the executor's ``spin_once``; never from
inside ``publish``, so a callback that publishes does not recurse.
"""

from __future__ import annotations

from collections import deque


class IntraProcessRoutes:
    """Per-topic in-process subscribers, their pending messages and each topic's history."""

    def __init__(self, topics):
        self.topics = set(topics)
        self.subscribers: dict = {t: [] for t in self.topics}
        self.history: dict = {}
        self.queue: deque = deque()
        self.delivered = 0

    def publish(self, topic: str, data: bytes, depth: int) -> None:
        for cb in self.subscribers[topic]:
            self.queue.append((cb, data))
        hist = self.history.get(topic)
        if hist is None or hist.maxlen != depth:
            hist = self.history[topic] = deque(hist or (), maxlen=depth)
        hist.append(data)

    def subscribe(self, topic: str, callback, depth: int) -> None:
        """Register ``callback(data)``; the topic's history (the last ``depth``) is queued for it."""
        self.subscribers[topic].append(callback)
        for data in list(self.history.get(topic, ()))[-depth:]:
            self.queue.append((callback, data))

    def drain(self) -> int:
        """Run the callbacks of the messages queued now (not of those they publish); how many."""
        n = len(self.queue)
        popleft = self.queue.popleft
        for _ in range(n):
            cb, data = popleft()
            cb(data)
        self.delivered += n
        return n


class Taps:
    """Several taps (objects with ``record(topic, data)``) as one: the recorder, and with --viz
    the Foxglove bridge."""

    def __init__(self, *taps):
        self.taps = taps
        self.record = taps[0].record if len(taps) == 1 else self._record_all

    def _record_all(self, topic: str, data: bytes) -> None:
        for tap in self.taps:
            tap.record(topic, data)


def _depth(qos_profile) -> int:
    """History depth of a QoSProfile, or of the int rclpy also takes for one."""
    return qos_profile if isinstance(qos_profile, int) else qos_profile.depth


def _serialized(msg) -> bytes:
    if isinstance(msg, bytes):
        return msg
    from rclpy.serialization import serialize_message

    return serialize_message(msg)


def in_process(cls, routes: IntraProcessRoutes, recorder):
    """``cls`` with its loop-topic publishers feeding ``recorder.record`` (the recorder, or
    `Taps`) and ``routes``, and
    its raw loop-topic subscriptions served by ``routes`` (from the constructor on)."""

    def create_publisher(self, msg_type, topic, qos_profile, *args, **kwargs):
        pub = super(sub, self).create_publisher(msg_type, topic, qos_profile, *args, **kwargs)
        name = pub.topic_name
        if name in routes.topics:
            publish, record, route, depth = pub.publish, recorder.record, routes.publish, _depth(qos_profile)
            readers = pub.get_subscription_count

            def publish_in_process(msg):
                if readers():  # on DDS only when someone outside the process listens
                    publish(msg)
                data = _serialized(msg)
                record(name, data)
                route(name, data, depth)

            pub.publish = publish_in_process
        return pub

    def create_subscription(self, msg_type, topic, callback, qos_profile, *args, raw: bool = False, **kwargs):
        name = self.resolve_topic_name(topic)
        if raw and name in routes.topics:
            routes.subscribe(name, callback, _depth(qos_profile))
            return None
        return super(sub, self).create_subscription(msg_type, topic, callback, qos_profile, *args, raw=raw, **kwargs)

    sub = type(
        cls.__name__,
        (cls,),
        {
            "create_publisher": create_publisher,
            "create_subscription": create_subscription,
            "__module__": cls.__module__,
        },
    )
    return sub

"""QoS profiles, chosen on purpose.

LOOP: the lock-step loop. Reliable (a lost sample would stall or desynchronise
the step protocol) and transient-local (a node that matches late, e.g. the
recorder, still gets what was published before the match), with a history deep
enough (1000 samples, 100 s of sim time) that a reader lagging behind on a loaded
machine does not lose samples.
RECORDER: the recorder's subscriptions, same contract, deep queue.
"""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LOOP = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

RECORDER = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=2000,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

# a viewer (progress display, inspection tools): reliable, volatile, shallow
VIEWER = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

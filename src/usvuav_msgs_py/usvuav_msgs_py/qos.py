"""QoS profiles, chosen on purpose.

LOOP: the lock-step loop. Reliable (a lost sample would stall or desynchronise
the step protocol) and transient-local (a node that matches late, e.g. the
recorder, still gets what was published before the match), with a history of
10000 samples (1000 s of sim time, more than the whole mission): a reader lagging
behind on a loaded machine loses nothing while the writer lives, and at the end of
a run each node waits until its readers have acknowledged (`runtime.run_node`).
At 750 steps/s a history of 1000 would be only 1.3 s of wall time.
RECORDER: the recorder's subscriptions, same contract, as deep.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LOOP = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

RECORDER = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# what is published once and holds for the whole run (the planned path, its markers): reliable and
# transient local, the last sample kept, as a latched topic of ROS 1 (a late viewer still gets it)
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# a viewer (progress display, inspection tools): reliable, volatile, shallow
VIEWER = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

# the free run's readers (controllers, guidance, link, plant): reliable and volatile, as deep as a
# second of 20 Hz states. The newest message is all they act on, and a node (re)started mid-run must
# not be handed the run's history (transient-local LOOP would replay it from t = 0)
LIVE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=20,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

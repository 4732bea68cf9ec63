"""`scripts/bench.sh` (``python -m usvuav_sim.bench``): how fast the closed loop runs, beside the ROS
floor. Numbers only.

Measurements, each in processes of its own (so their memory and CPU can be told apart):

floor
    A bare ring of 3 processes, one node each (ring0 -> ring1 -> ring2 -> ring0), as many
    as the hops on the loop's critical path per step (plant -> usv_controller ->
    quantizer_channel -> plant; the guidance runs one step ahead, off that path). One
    rosgraph_msgs/Clock (8-byte payload) per hop, QoS usvuav_msgs_py.qos.LOOP,
    EventsExecutor spin_once, a callback that only republishes. steps/s = ring round
    trips per second after a warm-up. Repeated (median reported, min and max beside),
    and once more with the 3 nodes in one process on one executor (``one_process``).
floor_graph
    The floor of the full system: the same six processes with the same topics, types, QoS,
    message sizes and publications and deliveries per step, in lock-step, with callbacks that only
    forward bytes (:mod:`usvuav_sim.bench.floor_graph`: the graph traced from the real nodes).
    steps/s over the timed steps; repeated 5 times; CPU per process over the timed part,
    printed beside the full system's (the difference is the price of our own code there). When
    the full system is measured too, each floor-graph run is followed by a full-system run capped at
    as many steps (``pair_ratios``; timed over all its steps, the first 200 included, while the floor
    graph times the 3000 after its 200; a scenario that ends sooner, as ship_short does at 832,
    ends sooner): ``full_system_over_floor_graph`` is the median of the pairs (the lower middle
    one of an even count), the two blocks' ratio beside it as ``..._blocks``. Before each run, the
    floor graph runs twice more: with the cores' arithmetic (each node burns the CPU microseconds a
    step the ``cores`` measurement, made first, gives its models and laws):
    ``floor_graph_with_cores_over_floor_graph``, the ratio the full system would reach if our code
    around the cores cost nothing (its ceiling); and as the bare nodes (``floor_graph --io``: that
    arithmetic and every message decoded, encoded, recorded as ours do):
    ``bare_nodes_over_floor_graph``, and ``full_system_over_bare_nodes`` repeat by repeat (the
    price of the rest of our code). ``ratio_intervals``: each median's distribution-free interval.
full_system
    The launcher (what scripts/run.sh execs) with every node in its own process,
    lock-step, recording on. steps/s over the lock-step part only: from the plant log's
    "starting lock-step" line to its "run ends" line (rclpy log stamps).
viz
    The same with ``--viz`` (the Foxglove bridge node) and a Foxglove WebSocket viewer
    (`usvuav_sim.viz.viewer`, in a thread of the bench) subscribed to every topic and
    reading the whole run: ``viz_over_full_system`` in ``ratios`` is what watching costs.
single_process
    The same run with every node in one process on one executor
    (``python -m usvuav_sim.run.single_process``), timed by the same two plant log lines.
cores
    The ROS-free cores in a plain Python loop: LVS (+ LVA), both controllers, the
    quantizers, ship and quadrotor models, waves and wind; no messages, no rclpy.
campaign
    One small campaign (20 ship_short runs, ``--quick`` 4 of 100 steps) on a LocalCluster of 1,
    then of 2 workers (:mod:`usvuav_sim.bench.campaign`), the pair 5 times in turn (``--quick``
    once; the median pair's ratio is reported): runs per minute, their ratio, the
    scheduler's cost per task from no-op tasks on the same cluster, and from those the wall time
    of 10,000 runs on 10 hosts x 8 cores.

Scenarios: floor_graph, full_system, single_process and cores run the default mission (``--quick``:
ship_short); the floor is repeated 3 times and the floor graph 5 times, 3000 steps each (``--quick``
once, 1000 steps).

Memory: VmHWM of each process (the high-water mark only grows, so the last 0.25 s sample
is the peak), and the largest VmRSS sampled during the lock-step part (without what the
launcher or single_process does after the run: metrics from the bag, the report). CPU:
utime + stime per process and per thread (Fast DDS threads vs the Python main thread),
over the lock-step part. "other load" is the CPU that processes outside the measurement
used meanwhile, in cores: on a shared 2-core machine it is the first thing to look at.
The bag size is per sim minute. Writes bench.json.

Modules, one job each. Imports run one way: ``cli`` -> the blocks -> ``common`` -> ``proc``, and
``stats`` (pure) below them; the blocks never import each other (``floor_graph_block`` imports
``floor_graph``, the graph's child processes, as ``ring``, ``cores`` and ``campaign`` hold theirs):

- ``cli``: the command line, the blocks in their order, bench.json; ``__main__`` runs it
- ``proc``: /proc sampling of a process tree, a child run in a sampled session, process labels
- ``common``: what the measurements share: a child's command and environment, its JSON line,
  the lock-step window, the plant's log, a run's block
- ``machine``: the machine and the versions
- ``ring``: block ``floor``, the bare ring's nodes (a child: ``python -m usvuav_sim.bench.ring``)
- ``floor_graph``: the real nodes' topic graph traced and its forwarding nodes (a child)
- ``floor_graph_block``: block ``floor_graph``, the graph's runs, its variants and pairs
- ``full_system``: blocks ``full_system`` and ``viz``, and the pairs' capped full system
- ``single_process``: block ``single_process``
- ``cores``: block ``cores``, the ROS-free loop (a child) and its microseconds per node
- ``campaign``: block ``campaign``, a campaign on a LocalCluster (a child) and its estimate
- ``stats``: medians, their intervals, the ratios
- ``table``: the printed table
"""

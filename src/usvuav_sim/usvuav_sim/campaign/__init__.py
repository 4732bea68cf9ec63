"""Campaigns: parameter sweeps over schemes and seeds, in parallel (`usvuav-campaign`, behind
scripts/campaign.sh). The modules: ``spec`` (the file), ``engine`` (running it, results.csv),
``dask_engine`` (the tasks on Dask), ``tls`` (the cluster's TLS folder, ``usvuav-tls``, and which
schedulers a campaign connects to), ``report`` and ``plots`` (its outputs), ``cli``.

A campaign file (YAML, e.g. ``config/campaigns/rho_tradeoff.yaml``)::

    name: rho_tradeoff            # optional, default: the file's stem
    description: "..."            # optional
    base: comparison              # scenario name (config/scenarios) or YAML file (relative to this file)
    schemes: [proposed, static_trigger]   # optional; default: the base scenario's schemes, else none
    grid:                         # swept for every scheme: {config key: [values]}
      plant.env.waves.hs_m: [0.3, 1.0]
    scheme_grids:                 # optional, swept for one scheme only (product with `grid`)
      proposed:
        # several keys separated by commas take the same value together (one grid axis)
        "quantizer_channel.tau_u.rho, quantizer_channel.tau_r.rho": [0.5, 0.7, 0.9]
    set: {plant.max_steps: 500}   # optional fixed overrides of config keys
    seeds: [1, 2, 3]              # non-empty list of ints (or {from: 1, to: 10})
    keep_bags: false              # optional: keep each run's bag (default: deleted after the metrics)
    wall_limit_s: 3600            # optional: abort a run after this long

A scheme is a name (config/schemes/, or an installed package's) or a scheme file beside the
campaign file. A config key is ``node.param``, a parameter the node knows (``params.known_params``:
its own and those of every registered law and link, e.g. ``quantizer_channel.tau_u.rho``,
``usv_controller.law``, ``usv_controller.los_pid.k_s``, ``plant.env.waves.hs_m``). Every combination scheme x grid point x seed is one run with
every node in one process (``single_process.run_single_process``), as a task on Dask
distributed (``dask_engine``: a LocalCluster of ``--jobs`` worker processes, or
``--scheduler tls://HOST:PORT --tls-dir DIR``), each worker with its own ``ROS_DOMAIN_ID`` (a per-host lock) and
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``. A run whose ``metrics.json`` exists beside the
params.yaml of the configuration it would run now is not run again (resume, ``is_done``).
Outputs in ``runs/campaigns/<name>/`` (or ``--out``): one folder per run with its metrics.json
(the campaign's scheme, seed and grid values under ``"campaign"``), ``results.csv`` (one row per
run), ``campaign_report.md`` (mean and 95 % interval per scheme and grid point across seeds;
for the Table 1 schemes x seeds without a grid, e.g. table1_seeds.yaml, also Table 1 in the
layout of the experiments report, ``analysis.tables.table1_lines``, with the claims judged on
the intervals) and
``tradeoff.png`` (transmissions against MAE z_se and MAE psi_e, Pareto front marked).

95 % intervals: mean +- t_{0.975, n-1} s / sqrt(n), the t quantile from scipy.stats
(``analysis.table1``).
"""

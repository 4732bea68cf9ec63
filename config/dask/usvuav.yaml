# Dask settings of usvuav's campaigns (docs/performance.md, "Campaigns"). campaign/dask_engine.py applies
# them to the LocalCluster it starts; on a cluster of your own, start every `dask scheduler` and
# `dask worker` with them: DASK_CONFIG=config/dask (README, "Campaigns on several hosts").
distributed:
  scheduler:
    work-stealing: false        # a run is one long task: nothing to steal, only CPU to lose
    worker-saturation: 1.0      # one run per worker at a time: no queue behind a long run
  worker:
    profile:
      enabled: false            # the statistical profiler samples every 10 ms
    memory:
      monitor-interval: 1s      # (100 ms) pause, spill and terminate react within 1 s; a run needs ~220 MB
  admin:
    tick:
      interval: 500ms           # (20 ms) the event loop's health check: a metric, it paces nothing
    system-monitor:
      interval: 2s              # (500 ms) CPU and memory for the dashboard

"""The machine the bench runs on and the versions it runs (bench.json's ``machine`` and ``versions``)."""

from __future__ import annotations

import os
import platform
import re

from usvuav_sim.bench.proc import read


def machine_info() -> dict:
    """Cores, CPU model, memory, kernel, platform, load average at the start."""
    cpu = ""
    for line in read("/proc/cpuinfo").splitlines():
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    mem = re.search(r"MemTotal:\s+(\d+)", read("/proc/meminfo"))
    return {
        "cores": os.cpu_count(),
        "cpu_model": cpu,
        "mem_total_mb": int(mem.group(1)) // 1024 if mem else None,
        "kernel": platform.release(),
        "platform": platform.platform(),
        "loadavg_at_start": os.getloadavg(),
    }


def versions() -> dict:
    """Python's, rclpy's, the libraries' and the RMW's versions (None where not installed)."""
    from importlib import metadata

    def v(*dists):
        for d in dists:
            try:
                return metadata.version(d)
            except metadata.PackageNotFoundError:
                continue
        return None

    return {
        "python": platform.python_version(),
        "rclpy": v("ros-rclpy", "ros-jazzy-rclpy", "rclpy"),
        "numpy": v("numpy"),
        "rosbags": v("rosbags"),
        "mcap": v("mcap"),
        "fastdds": v("ros-fastrtps"),
        "rmw": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") + " " + (v("ros-rmw-fastrtps-cpp") or ""),
    }

"""The benchmark writes what it measured (numbers only: no speed is asserted here)."""
import json
import subprocess
import sys

from usvuav_sim.run import bench


def test_ratios_from_the_blocks():
    r = {"floor": {"steps_per_s": 1000.0}, "full_system": {"steps_per_s": 250.0},
         "single_process": {"steps_per_s": 1000.0}, "cores": {"steps_per_s": 5000.0}}
    assert bench.ratios(r) == {"full_system_over_floor": 0.25, "single_process_over_full_system": 4.0,
                               "cores_over_full_system": 20.0}
    assert bench.ratios({"cores": {"steps_per_s": 5000.0}}) == {}  # nothing to compare with


def test_quick_cores_block_and_machine(tmp_path):
    out = tmp_path / "sub" / "bench.json"  # the folder does not exist yet
    p = subprocess.run([sys.executable, "-m", "usvuav_sim.run.bench", "--quick", "--only", "cores", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads(out.read_text())
    assert r["machine"]["cores"] >= 1 and r["versions"]["rclpy"]
    c = r["cores"]
    assert c["finished"] and not c["rclpy_imported"] and c["steps_per_s"] > 0
    assert "cores, plain Python" in p.stdout

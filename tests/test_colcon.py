"""The full-ROS path: `colcon build` of a copy of the tree, then a node started from the
install space (`install/<pkg>/lib/<pkg>/<node>`, what `ros2 run` calls) finds its
configuration through the ament index."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, free_domain_id

pytestmark = pytest.mark.slow

colcon = shutil.which("colcon", path=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    if colcon is None:
        pytest.skip("colcon is not installed (pip install colcon-core colcon-ros)")
    ws = tmp_path_factory.mktemp("ws")
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for rel in files.decode().split("\0"):
        if rel.startswith("src/") or rel.startswith("config/"):
            dst = ws / rel
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, dst, follow_symlinks=False)
    p = subprocess.run([colcon, "build"], cwd=ws, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    # from here on the only copy of config/ is the installed one
    shutil.rmtree(ws / "config")
    (ws / "src" / "usvuav_msgs_py" / "config").unlink()
    return ws


def run_installed(ws, pkg, node, *ros_args, timeout=60):
    script = (
        f". {ws}/install/setup.sh && export AMENT_PREFIX_PATH=\"$AMENT_PREFIX_PATH:{sys.prefix}\" && "
        f"exec {ws}/install/{pkg}/lib/{pkg}/{node} --ros-args " + " ".join(ros_args)
    )
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(80)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("USVUAV_CONFIG_DIR", None)
    return subprocess.run(["sh", "-c", script], cwd="/", env=env, capture_output=True, text=True, timeout=timeout)


def test_colcon_build_installs_every_node_and_the_config(built):
    for pkg, nodes in {
        "usvuav_sim": ["plant", "recorder"],
        "usvuav_guidance": ["guidance"],
        "usvuav_control": ["usv_controller", "uav_controller", "quantizer_channel"],
    }.items():
        for n in nodes:
            assert (built / "install" / pkg / "lib" / pkg / n).is_file(), (pkg, n)
    share = built / "install" / "usvuav_msgs_py" / "share" / "usvuav_msgs_py" / "config"
    assert (share / "defaults.yaml").is_file() and (share / "scenarios" / "mission.yaml").is_file()
    assert (built / "install" / "share" / "ament_index").exists() or (
        built / "install" / "usvuav_sim" / "share" / "ament_index" / "resource_index" / "packages" / "usvuav_sim"
    ).is_file()


def test_installed_node_starts_and_finds_its_config_through_the_ament_index(built):
    # the plant loads every default from share/usvuav_msgs_py/config, validates, then waits
    # for the rest of the system, which never comes: exit 4 with that message
    p = run_installed(built, "usvuav_sim", "plant", "-p", "startup_timeout_s:=1.0")
    assert p.returncode == 4, p.stdout + p.stderr
    assert "nodes not up" in p.stdout + p.stderr


def test_installed_node_rejects_a_bad_parameter_by_name(built):
    p = run_installed(built, "usvuav_guidance", "guidance", "-p", "usv.u_d:=-1.0")
    assert p.returncode == 2
    assert "guidance.usv.u_d" in p.stderr and "must be" in p.stderr

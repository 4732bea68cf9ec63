"""`usvuav-bag echo` and `usvuav-bag export`: a bag's numbers as CSV without replaying it, checked against
the values a hand-written bag holds (tests/test_report.py's run of known poses and commands)."""

import csv
import io
import math
import subprocess
import sys

import pytest
from test_report import SINGLE, write_run

from usvuav_sim.bag import export as X
from usvuav_sim.bag.info import BagError


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return write_run(tmp_path_factory.mktemp("bag") / "run", **SINGLE) / "bag"


def test_echo_csv_has_the_stamp_first_and_a_column_per_field(bag):
    out = io.StringIO()
    n = X.echo(bag, "/usv/cmd", True, out)
    rows = list(csv.reader(io.StringIO(out.getvalue())))
    head, body = rows[0], rows[1:]
    assert n == len(body) == 101 and head[:2] == ["stamp_s", "log_time_s"]
    assert "wrench.force.x" in head and "wrench.torque.z" in head and "header.frame_id" in head
    fx, tz = head.index("wrench.force.x"), head.index("wrench.torque.z")
    assert [float(r[0]) for r in body[:3]] == pytest.approx([0.0, 0.1, 0.2])
    assert [float(r[fx]) for r in body] == pytest.approx(list(SINGLE["tau_u"]))
    assert [float(r[tz]) for r in body] == pytest.approx(list(SINGLE["tau_r"]))


def test_echo_yaml_blocks_and_a_pose_quaternion(bag):
    out = io.StringIO()
    X.echo(bag, "/usv/pose", False, out)
    first = out.getvalue().split("---\n")[0].splitlines()
    fields = dict(line.split(": ", 1) for line in first)
    assert float(fields["pose.position.x"]) == pytest.approx(10.0 - SINGLE["d"][0])
    w, z = float(fields["pose.orientation.w"]), float(fields["pose.orientation.z"])
    assert 2 * math.atan2(z, w) == pytest.approx(SINGLE["psi_e_rad"])


def test_export_writes_one_csv_per_topic(bag, tmp_path):
    done = X.export(bag, ["/usv/pose", "/guidance/status"], tmp_path / "csv")
    assert {t: n for t, (_, n) in done.items()} == {"/usv/pose": 101, "/guidance/status": 101}
    status = list(csv.DictReader(open(tmp_path / "csv" / "guidance_status.csv")))
    # a column per status and key, as PlotJuggler names them: the guidance's progress a number each row
    progress = [k for k in status[0] if k.endswith("/progress")]
    assert len(progress) == 1 and progress[0].split("/")[0] + "/level" in status[0], list(status[0])
    values = [float(r[progress[0]]) for r in status]
    assert values == sorted(values) and 0.0 <= values[0] < values[-1] <= 1.0, values
    every = X.export(bag, None, tmp_path / "all")
    assert set(every) >= {"/usv/pose", "/usv/cmd", "/usv/reference/pose", "/guidance/status"}


def test_a_topic_not_in_the_bag_is_refused_with_the_ones_it_has(bag):
    with pytest.raises(BagError, match=r"no topic /nope in the bag \(it has: .*/usv/pose"):
        X.echo(bag, "/nope", True, io.StringIO())
    p = subprocess.run(
        [sys.executable, "-m", "usvuav_sim.bag.cli", "echo", str(bag), "/nope"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1


def test_echo_of_a_diagnostic_topic_prints_each_messages_own_keys(tmp_path):
    """/diagnostics carries a status per node: echo prints each message with its own keys (and its
    hardware_id), CSV a column for every key of the topic, empty where a message lacks it."""
    from test_report import BagMaker

    b = BagMaker(tmp_path / "bag")
    T = b.T
    for k, (name, hw, values) in enumerate([("plant", "", {"steps": 1}), ("guidance", "gps0", {"progress": 0.5})]):
        st = T["diagnostic_msgs/msg/DiagnosticStatus"](
            level=0,
            name=name,
            message="",
            hardware_id=hw,
            values=[T["diagnostic_msgs/msg/KeyValue"](key=key, value=str(v)) for key, v in values.items()],
        )
        msg = T["diagnostic_msgs/msg/DiagnosticArray"](header=b.header(k * 10**8, ""), status=[st])
        b.write("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", k * 10**8, msg)
    b.close()
    out = io.StringIO()
    assert X.echo(tmp_path / "bag", "/diagnostics", False, out) == 2
    first, second = (dict(ln.split(": ", 1) for ln in blk.splitlines()) for blk in out.getvalue().split("---\n")[:2])
    assert first["plant/steps"] == "1" and not any(k.startswith("guidance/") for k in first), first
    assert second["guidance/progress"] == "0.5" and second["guidance/hardware_id"] == "gps0", second
    assert "plant/steps" not in second
    out = io.StringIO()
    assert X.echo(tmp_path / "bag", "/diagnostics", True, out) == 2
    head, row1, row2 = list(csv.reader(io.StringIO(out.getvalue())))
    assert row1[head.index("plant/steps")] == "1" and row1[head.index("guidance/progress")] == ""
    assert row2[head.index("guidance/progress")] == "0.5" and row2[head.index("plant/steps")] == ""

"""The fault envelope's reading of campaign results (usvuav_sim.campaign.envelope)."""

import pytest

from usvuav_sim.campaign.envelope import AXES, envelope, main, saturated, succeeded

LOSS = "quantizer_channel.usv.faults.loss_probability"


def _row(law, loss, seed, tilt=10.0, meet=0.5, completed="True", sat=0):
    r = {
        "name": f"{law}{loss}{seed}",
        "scheme": "proposed",
        "seed": str(seed),
        "uav_controller.law": law,
        LOSS: str(loss),
        "quantizer_channel.uav.faults.loss_probability": str(loss),
        "path_completed": completed,
        "mae_z_se_m": str(5.0 + 10 * loss),
        "uav.max_tilt_deg": str(tilt),
        "uav.rendezvous_distance_m": str(meet),
        "aborted": "False",
    }
    r.update(
        {
            k: "0"
            for k in (
                "saturated_steps.tau_u",
                "saturated_steps.tau_r",
                "uav.saturated_steps.f_f",
                "uav.saturated_steps.tau_phi",
                "uav.saturated_steps.tau_theta",
                "uav.saturated_steps.tau_psi",
            )
        }
    )
    r["saturated_steps.tau_r"] = str(sat)
    return r


def _campaign_dir(d, rows):
    """A campaign folder holding only its results.csv of ``rows``."""
    import csv

    d.mkdir()
    with open(d / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return d


def test_success_needs_every_target():
    assert succeeded(_row("a", 0.0, 1))
    assert not succeeded(_row("a", 0.0, 1, tilt=35.1))
    assert not succeeded(_row("a", 0.0, 1, meet=5.1))
    assert not succeeded(_row("a", 0.0, 1, completed="False"))
    assert succeeded(_row("a", 0.0, 1, sat=1)) and saturated(_row("a", 0.0, 1, sat=1))  # counted beside it
    assert not saturated(_row("a", 0.0, 1))


def test_the_envelope_groups_by_law_and_fault_level(tmp_path):
    rows = [_row("cascaded_pid", lv, s, tilt=10 + 100 * lv * s) for lv in (0.0, 0.2) for s in (1, 2, 3)]
    axis, laws = envelope(rows)
    assert axis == LOSS and list(laws) == ["cascaded_pid"]
    (x0, n0, ok0, z0, _, _, strict0), (x1, n1, ok1, z1, t1, s1, _) = laws["cascaded_pid"]
    assert strict0 == 1.0  # no saturated command in them
    assert (x0, n0, ok0) == (0.0, 3, 1.0) and x1 == pytest.approx(20.0) and n1 == 3
    assert ok1 == pytest.approx(1 / 3)  # tilts 30, 50, 70: one within 35 deg
    assert z1[0] == pytest.approx(7.0) and t1[0] == pytest.approx(50.0)
    with pytest.raises(ValueError, match="not an envelope campaign"):
        envelope([_row("a", 0.1, 1), _row("a", 0.1, 2)])  # nothing swept
    d = _campaign_dir(tmp_path / "c", rows)
    main([str(tmp_path / "env.png"), str(d)])
    assert (tmp_path / "env.png").stat().st_size > 10_000 and "| packet loss [%] | 20 |" in (
        tmp_path / "env.md"
    ).read_text()
    assert set(AXES) >= {LOSS}


def test_the_envelope_page_of_usvuav_docs_results(tmp_path):
    """usvuav-docs results --envelope: one page with the envelope's table (its numbers those of the
    campaigns' results.csv) and its figure, stamped, listed on the index."""
    import subprocess
    import sys
    from pathlib import Path

    rows = [_row("cascaded_pid", lv, s, tilt=10 + 100 * lv * s) for lv in (0.0, 0.2) for s in (1, 2, 3)]
    d = _campaign_dir(tmp_path / "envelope_loss", rows)
    out = tmp_path / "results"
    docs = Path(sys.executable).parent / "usvuav-docs"
    p = subprocess.run([docs, "results", out, "--envelope", d], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    page = (out / "envelope.md").read_text()
    assert page.startswith("# The fault envelope") and f"--envelope {d}`" in page
    assert "| packet loss [%] | 20 | cascaded_pid | 3 | 33 % | 7.00 ± 0.00 | 50.0 ± 49.7 | 0 % | 33 % |" in page, page
    assert (out / "img" / "envelope.png").stat().st_size > 10_000
    assert "[The fault envelope](envelope.md)" in (out / "index.md").read_text()
    p = subprocess.run([docs, "results", out, "--envelope", tmp_path / "nope"], capture_output=True, text=True)
    assert p.returncode == 2 and "results.csv not found" in p.stderr, p.stderr


def test_the_strict_share_leaves_out_a_run_with_a_command_at_its_limit():
    """The stricter reading (success and no command at its limit) beside success."""
    rows = [_row("a", lv, s, sat=1 if s == 1 else 0) for lv in (0.0, 0.2) for s in (1, 2)]
    rows += [_row("a", lv, 3, tilt=40.0, sat=1) for lv in (0.0, 0.2)]  # failed and saturated
    rows += [_row("a", lv, 4, tilt=40.0) for lv in (0.0, 0.2)]  # failed, nothing saturated
    _, laws = envelope(rows)
    # succeeded 2 of 4; saturated 2 of 4; succeeded and unsaturated: seed 2 alone
    assert [(p[2], p[5], p[6]) for p in laws["a"]] == [(0.5, 0.5, 0.25), (0.5, 0.5, 0.25)]

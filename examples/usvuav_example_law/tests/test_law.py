"""The example law, installed into the usvuav venv: found by name, validated with its defaults, and
flown on the cores (ROS-free) in the comparison scenario behind its scheme."""

import math

import numpy as np
import pytest
from usvuav_example_law.law import PdShipController

from usvuav_control.factories import ship_controller
from usvuav_control.interfaces import ShipController
from usvuav_msgs_py.params import ConfigError, load_config
from usvuav_msgs_py.schemes import load_scheme, scheme_file
from usvuav_sim.run.closed_loop import ClosedLoop


def test_the_law_is_found_by_name_with_its_defaults():
    cfg = load_config(overrides={"usv_controller": {"law": "example_pd"}})["usv_controller"]
    assert cfg["example_pd.k_heading"] == PdShipController.PARAMS["example_pd.k_heading"].default
    law = ship_controller(cfg)
    assert isinstance(law, PdShipController) and isinstance(law, ShipController)
    assert law.errors is None and law.diagnostics() == {"samples": 0}


def test_a_gain_can_be_overridden_and_a_bad_one_is_refused():
    cfg = load_config(overrides={"usv_controller": {"law": "example_pd", "example_pd.k_heading": 0.3}})
    assert ship_controller(cfg["usv_controller"]).p["k_heading"] == 0.3
    with pytest.raises(ConfigError, match=r"usv_controller\.example_pd\.k_u = 0\.5 must be at least 3 k_s"):
        load_config(overrides={"usv_controller": {"law": "example_pd", "example_pd.k_u": 0.5}})


def test_the_scheme_is_found_through_its_entry_point():
    s = load_scheme("example_pd")
    assert s.title == "Example PD, continuous" and s.settings["usv_controller"] == {"law": "example_pd"}


def test_it_follows_the_lvs_in_the_comparison_within_its_limits():
    cfg = load_config("comparison", {"/**": {"seed": 1}}, [scheme_file("example_pd")])
    c = cfg["usv_controller"]
    log = ClosedLoop(cfg).run()
    assert log.finished
    keep = log.t >= cfg["plant"]["t_settle_s"]
    d = log.lvs[keep, :2] - log.ship[keep, :2]
    z_se = np.hypot(d[:, 0], d[:, 1])
    psi_e = np.angle(np.exp(1j * (log.ship[keep, 2] - np.arctan2(d[:, 1], d[:, 0]))))  # eq (30), wrapped
    assert np.mean(z_se) < c["delta"] + 2.0
    assert math.degrees(np.mean(np.abs(psi_e))) < 5.0
    for i, limit in enumerate((c["tau_u_max"], c["tau_r_max"])):
        assert np.max(np.abs(log.usv_raw[:, i])) < limit  # no input at its limit
    assert log.ship[:, 3].min() >= 0.0  # no reversal
    law = log.controllers["usv"]
    assert law.saturated == {"tau_u": 0, "tau_r": 0} and law.diagnostics() == {"samples": len(log.t)}

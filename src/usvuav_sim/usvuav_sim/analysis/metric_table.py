"""The one table of metrics: each index of metrics.json with its label, unit and vehicle, and where it
appears (Table 1's rows, results.csv's columns, a run's metrics table). Every label, CSV column and
Table 1 row derives from here; the numbers themselves come from ``analysis.metrics``."""

from __future__ import annotations

from dataclasses import dataclass

from usvuav_msgs_py.schema import UAV_CHANNELS, USV_CHANNELS


@dataclass(frozen=True)
class Metric:
    key: str  # in metrics.json's vehicle block ("saturated_steps.tau_u" for a nested one)
    label: str
    unit: str = ""
    vehicle: str = "usv"  # usv | uav
    table1: str = ""  # the paper's Table 1 row "INDEX|item" where it has one
    csv: bool = True  # a column of a campaign's results.csv (aggregated across seeds)
    settled: bool = False  # also over t >= t_settle ("settled.<key>", metrics.json's settled block)
    percent: bool = False  # a fraction, printed in per cent

    @property
    def column(self) -> str:
        """Its results.csv column: the key, "uav.<key>" for the drone's."""
        return self.key if self.vehicle == "usv" else f"uav.{self.key}"


def _channel_metrics(channels, vehicle: str, units: dict) -> list:
    """MCI and MVC of eq (60) per channel (every MCI, then every MVC); the ship's are Table 1 rows and
    results.csv columns."""
    ship = vehicle == "usv"
    return [
        Metric(
            f"{idx.lower()}_{ch}",
            f"{idx} {ch}",
            units[ch],
            vehicle,
            f"{idx}|{ch} ({units[ch]})" if ship else "",
            csv=ship,
            settled=ship,
        )
        for idx in ("MCI", "MVC")
        for ch in channels
    ]


_USV_UNITS = {"tau_u": "N", "tau_r": "N m"}
_UAV_UNITS = {"f_f": "N", "tau_phi": "N m", "tau_theta": "N m", "tau_psi": "N m"}

# the ship's, in results.csv's order (the Table 1 rows keep the paper's order: TABLE1_ORDER)
USV_METRICS = (
    Metric("mae_z_se_m", "MAE z_se", "m", table1="MAE|z_se (m)", settled=True),
    Metric(
        "mae_psi_e_deg", "MAE psi_e vs psi_sd, eq 30", "deg", table1="MAE|psi_e vs psi_sd, eq 30 (deg)", settled=True
    ),
    Metric(
        "mae_psi_e_lvs_deg",
        "MAE psi_e vs psi_sl, eq 17",
        "deg",
        table1="MAE|psi_e vs psi_sl, eq 17 (deg)",
        settled=True,
    ),
    *_channel_metrics(USV_CHANNELS, "usv", _USV_UNITS),
    *[Metric(f"transmissions_{c}", f"transmissions {c}", settled=True) for c in USV_CHANNELS],
    *[
        Metric(f"transmission_fraction_{c}", f"{c} changes (fraction of steps)", settled=True, percent=True)
        for c in USV_CHANNELS
    ],
    *[Metric(f"flip_backs_{c}", f"flip-backs {c} (undone within 10 steps)", settled=True) for c in USV_CHANNELS],
    Metric("path_completed", "path completed"),
    Metric("min_surge_mps", "lowest surge speed, below 0 a reversal", "m/s"),
    *[Metric(f"saturated_steps.{c}", f"saturated steps {c}") for c in USV_CHANNELS],
    Metric("lost_commands", "lost commands", csv=False),
    Metric("end_distance_m", "distance to the end point", "m", csv=False),
)
UAV_METRICS = (
    Metric("mae_x_ae_m", "UAV MAE x_ae", "m", "uav"),
    Metric("mae_y_ae_m", "UAV MAE y_ae", "m", "uav"),
    Metric("mae_z_ae_m", "UAV MAE z_ae", "m", "uav"),
    Metric("mae_psi_ae_deg", "UAV MAE psi_ae", "deg", "uav"),
    Metric("max_tilt_deg", "UAV largest tilt", "deg", "uav"),
    Metric("rendezvous_distance_m", "UAV rendezvous distance (to the ship at the end)", "m", "uav"),
    *[
        Metric(f"transmission_fraction_{c}", f"UAV {c} changes (fraction of steps)", vehicle="uav", percent=True)
        for c in UAV_CHANNELS
    ],
    *[Metric(f"flip_backs_{c}", f"UAV flip-backs {c}", vehicle="uav") for c in UAV_CHANNELS],
    *[Metric(f"saturated_steps.{c}", f"UAV saturated steps {c}", vehicle="uav") for c in UAV_CHANNELS],
    *_channel_metrics(UAV_CHANNELS, "uav", _UAV_UNITS),
    *[Metric(f"transmissions_{c}", f"UAV transmissions {c}", vehicle="uav", csv=False) for c in UAV_CHANNELS],
)
METRICS = USV_METRICS + UAV_METRICS
BY_COLUMN = {m.column: m for m in METRICS}

# Table 1's rows in the paper's order: (index, item, key, unit)
TABLE1_ORDER = ("mae_z_se_m", "mae_psi_e_lvs_deg", "mae_psi_e_deg", "mci_tau_u", "mci_tau_r", "mvc_tau_u", "mvc_tau_r")
TABLE1_ROWS = tuple(
    (m.table1.split("|")[0], m.table1.split("|")[1], m.key, m.unit)
    for k in TABLE1_ORDER
    for m in USV_METRICS
    if m.key == k
)
TABLE1_KEYS = tuple(m.key for m in USV_METRICS if m.settled)  # the indexes with a settled block too
# results.csv: the ship's whole-run columns, then the settled ones; the drone's where it flies
INDICES = (*(m.key for m in USV_METRICS if m.csv), *(f"settled.{k}" for k in TABLE1_KEYS))
UAV_KEYS = tuple(m.key for m in UAV_METRICS if m.csv)
UAV_INDICES = tuple(f"uav.{k}" for k in UAV_KEYS)
DERIVED = ("transmissions_total",)  # tau_u + tau_r, the x axis of the trade-off plot


def metric(column: str) -> Metric | None:
    """The metric of a results.csv column or metrics key ("settled.<key>" and "uav.<key>" included)."""
    base = column.split(".", 1)[1] if column.startswith("settled.") else column
    return BY_COLUMN.get(base)


def key_label(column: str) -> str:
    """'MAE z_se (m)', 'MAE z_se, settled (m)' for 'settled.mae_z_se_m', else the column spelt out."""
    m = metric(column)
    if m is None:
        return column.replace("_", " ")
    return m.label + (", settled" if column.startswith("settled.") else "") + (f" ({m.unit})" if m.unit else "")

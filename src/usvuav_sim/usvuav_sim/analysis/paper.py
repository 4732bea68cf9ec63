"""The paper's own numbers and claims (Section 5.2, Table 1; reference sheet section 7): reference
data, not ours. They apply only to the paper's three schemes (a scheme file's ``paper`` says which
column it is)."""

from __future__ import annotations

# Table 1, "Quantitative results for the proposed scheme and [41,42]" (the Section 5.2 comparison run)
PAPER_TABLE1 = {
    "proposed": {
        "mae_z_se_m": 4.6514,
        "mae_psi_e_deg": 1.6166,
        "mci_tau_u": 6.8081e5,
        "mci_tau_r": 2.6401e7,
        "mvc_tau_u": 311.2944,
        "mvc_tau_r": 181.8856,
    },
    "static_trigger": {
        "mae_z_se_m": 7.5154,
        "mae_psi_e_deg": 5.7898,
        "mci_tau_u": 7.5571e5,
        "mci_tau_r": 5.5122e7,
        "mvc_tau_u": 5.5306e3,
        "mvc_tau_r": 2.4439e4,
    },
    "adaptive_fuzzy": {
        "mae_z_se_m": 1.9344,
        "mae_psi_e_deg": 2.5223,
        "mci_tau_u": 7.3835e5,
        "mci_tau_r": 6.0491e7,
        "mvc_tau_u": 2.6188e3,
        "mvc_tau_r": 7.9108e4,
    },
}
for (
    _v
) in PAPER_TABLE1.values():  # the paper's one psi_e, beside both of our readings of it (docs/equations.md, "psi_e")
    _v["mae_psi_e_lvs_deg"] = _v["mae_psi_e_deg"]

# The claims of Section 5.2: (letter, title, judged comparisons (key, scheme a, scheme b: a lower than
# b), shown for reference, the paper's word where its Table 1 has no numbers for it)
PAPER_CLAIMS = (
    (
        "a",
        "Higher tracking accuracy than [41]: MAE z_se and MAE psi_e of the proposed scheme are lower "
        "(Section 5.2, Figure 10)",
        (("mae_z_se_m", "proposed", "static_trigger"), ("mae_psi_e_deg", "proposed", "static_trigger")),
        (),
        None,
    ),
    (
        "b",
        "Lower energy consumption: MCI tau_u and MCI tau_r of the proposed scheme are lower than both "
        "[41] and [42] (Section 5.2, Table 1)",
        (
            ("mci_tau_u", "proposed", "static_trigger"),
            ("mci_tau_u", "proposed", "adaptive_fuzzy"),
            ("mci_tau_r", "proposed", "static_trigger"),
            ("mci_tau_r", "proposed", "adaptive_fuzzy"),
        ),
        (),
        None,
    ),
    (
        "c",
        "Far fewer command changes: MVC tau_u and MVC tau_r of the proposed scheme are lower than both "
        "[41] and [42] (Table 1)",
        (
            ("mvc_tau_u", "proposed", "static_trigger"),
            ("mvc_tau_u", "proposed", "adaptive_fuzzy"),
            ("mvc_tau_r", "proposed", "static_trigger"),
            ("mvc_tau_r", "proposed", "adaptive_fuzzy"),
        ),
        (),
        None,
    ),
    (
        "d",
        "Reduced communication against [42]: fewer transmissions on tau_u and tau_r (Section 5.2)",
        (("transmissions_tau_u", "proposed", "adaptive_fuzzy"), ("transmissions_tau_r", "proposed", "adaptive_fuzzy")),
        (),
        "stated in the text (\"effectively reduces the communication frequency with minimal loss of error "
        "accuracy\"); Table 1 gives no counts ([42] sends every sample)",
    ),
    (
        "e",
        "Fewer transmissions than [41] on tau_u and tau_r (Figure 12)",
        (("transmissions_tau_u", "proposed", "static_trigger"), ("transmissions_tau_r", "proposed", "static_trigger")),
        (),
        "Figure 12 shows the quantization intervals beside the triggering intervals of [41]; the paper "
        "gives no counts and states no ranking",
    ),
    (
        "f",
        "Attitude loop better than [42]: MAE psi_e of the proposed scheme is lower; the paper concedes "
        "a larger position error z_se than [42] (Section 5.2)",
        (("mae_psi_e_deg", "proposed", "adaptive_fuzzy"),),
        (("mae_z_se_m", "proposed", "adaptive_fuzzy"),),
        None,
    ),
)

# The question a control reviewer asks first, ours (no paper numbers): does the adaptive fuzzy DSC beat
# a tuned PID at equal bandwidth? Same layout; the paper's word is that it was not asked there.
BASELINE_CLAIMS = (
    (
        "g",
        "The adaptive fuzzy DSC tracks better than a tuned LOS-PID, both sending every sample: MAE z_se and "
        "MAE psi_e of [42] lower than LOS-PID's",
        (("mae_z_se_m", "adaptive_fuzzy", "los_pid"), ("mae_psi_e_deg", "adaptive_fuzzy", "los_pid")),
        (("mvc_tau_u", "adaptive_fuzzy", "los_pid"), ("mvc_tau_r", "adaptive_fuzzy", "los_pid")),
        "not compared in the paper (its baselines are the same adaptive fuzzy law behind other links)",
    ),
    (
        "h",
        "... and behind the same hysteresis quantizer: MAE z_se and MAE psi_e of the proposed scheme lower "
        "than LOS-PID's behind it",
        (("mae_z_se_m", "proposed", "los_pid_hysteresis"), ("mae_psi_e_deg", "proposed", "los_pid_hysteresis")),
        (("mvc_tau_u", "proposed", "los_pid_hysteresis"), ("mvc_tau_r", "proposed", "los_pid_hysteresis")),
        "not compared in the paper",
    ),
    (
        "i",
        "The adaptive fuzzy DSC sends less than the LOS-PID through the same quantizer: fewer transmissions "
        "on tau_u and tau_r",
        (
            ("transmissions_tau_u", "proposed", "los_pid_hysteresis"),
            ("transmissions_tau_r", "proposed", "los_pid_hysteresis"),
        ),
        (),
        "not compared in the paper",
    ),
)

# What the quantizer costs each law: (law's name, its scheme with the continuous link, behind the hysteresis
# quantizer), and the indexes the cost is read on
QUANTIZER_COST = (("adaptive fuzzy DSC", "adaptive_fuzzy", "proposed"), ("LOS-PID", "los_pid", "los_pid_hysteresis"))
COST_KEYS = (
    "mae_z_se_m",
    "mae_psi_e_deg",
    "mvc_tau_u",
    "mvc_tau_r",
    "transmission_fraction_tau_u",
    "transmission_fraction_tau_r",
)

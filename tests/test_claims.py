"""The baseline question and the quantizer's cost, judged on hand-made campaign intervals: claims g-i
(the adaptive fuzzy DSC against the LOS-PID), the paired differences against a hand computation
(t_{0.975,2} = 4.3027), and the schemes that are not the paper's: no paper column for them."""

import math

import pytest

from usvuav_sim.analysis import claims as CL
from usvuav_sim.analysis import report as R
from usvuav_sim.analysis import table1 as T1
from usvuav_sim.analysis import tables as TB
from usvuav_sim.analysis.paper import BASELINE_CLAIMS

SCHEMES = ("proposed", "static_trigger", "adaptive_fuzzy", "los_pid", "los_pid_hysteresis")
# per scheme and seed 1..3: settled MAE z_se, MAE psi_e (eq 30), transmissions tau_u, tau_r, fraction tau_u
VALUES = {
    "proposed": [(5.8, 1.7, 50, 80, 0.029), (5.9, 1.8, 52, 84, 0.030), (5.85, 1.75, 48, 82, 0.028)],
    "static_trigger": [(5.9, 1.3, 200, 90, 0.12), (5.9, 1.3, 210, 95, 0.12), (5.9, 1.3, 205, 92, 0.12)],
    "adaptive_fuzzy": [(5.8, 1.3, 1690, 1690, 1.0), (5.9, 1.3, 1690, 1690, 1.0), (5.85, 1.3, 1690, 1690, 1.0)],
    "los_pid": [(5.1, 0.8, 1690, 1690, 1.0), (5.1, 0.78, 1690, 1690, 1.0), (5.05, 0.8, 1690, 1690, 1.0)],
    "los_pid_hysteresis": [(5.1, 0.95, 63, 100, 0.037), (5.12, 0.96, 65, 104, 0.038), (5.08, 0.94, 61, 102, 0.036)],
}


def rows():
    out = []
    for s, vals in VALUES.items():
        for seed, (z, psi, tu, tr, fu) in enumerate(vals, start=1):
            out.append(
                {
                    "name": f"{s}__seed{seed}",
                    "scheme": s,
                    "seed": str(seed),
                    "aborted": "False",
                    "settled.mae_z_se_m": str(z),
                    "settled.mae_psi_e_deg": str(psi),
                    "settled.transmissions_tau_u": str(tu),
                    "settled.transmissions_tau_r": str(tr),
                    "settled.transmission_fraction_tau_u": str(fu),
                }
            )
    return out


@pytest.fixture
def intervals():
    rs = rows()
    return T1.intervals_from_aggregate(T1.aggregate(rs, []), "hand", "hand", "comparison", 0, rs)


def test_baseline_claims_by_the_intervals(intervals):
    cs = {c.letter: c for c in CL.claims({}, intervals, "settled.", BASELINE_CLAIMS)}
    # g: [42]'s z_se 5.85 vs LOS-PID's 5.08: higher, intervals apart -> does not hold
    assert cs["g"].verdict == "does not hold" and "higher, intervals apart" in cs["g"].ours
    assert cs["h"].verdict == "does not hold"
    # i: the proposed scheme sends fewer changes than the PID behind the same quantizer
    assert cs["i"].verdict == "holds" and cs["i"].paper == "not compared in the paper"


def test_paired_difference_is_the_t_interval_of_the_per_seed_differences(intervals):
    d = intervals.paired_difference("settled.mae_psi_e_deg", "los_pid_hysteresis", "los_pid")
    diffs = [0.95 - 0.8, 0.96 - 0.78, 0.94 - 0.8]
    m = sum(diffs) / 3
    s = math.sqrt(sum((x - m) ** 2 for x in diffs) / 2)
    assert d[0] == pytest.approx(m, rel=1e-12) and d[2] == 3
    assert d[1] == pytest.approx(4.3027 * s / math.sqrt(3), rel=1e-4)
    # a constant difference: the interval is the point
    assert intervals.paired_difference("settled.transmissions_tau_u", "los_pid", "adaptive_fuzzy") == (0.0, 0.0, 3)
    assert intervals.paired_difference("settled.mae_z_se_m", "los_pid", "nobody") is None


def test_quantizer_cost_table_per_law(intervals):
    lines = TB.quantizer_cost_lines({}, intervals)
    text = "\n".join(lines)
    assert "adaptive fuzzy DSC" in text and "LOS-PID" in text
    row = next(line for line in lines if line.startswith("| LOS-PID") and "psi_e" in line)
    assert "0.15667 ± 0.052 deg" in row  # the mean of 0.15, 0.18, 0.14; 4.3027 x 0.0208 / sqrt(3)
    frac = next(line for line in lines if line.startswith("| adaptive fuzzy DSC") and "tau_u changes" in line)
    assert "-97.1" in frac and "percentage points" in frac  # 0.029 - 1.0 etc.: -97.1 points


def test_report_sections_for_five_schemes(intervals):
    text = "\n".join(R.claims_section({}, intervals))
    assert "### (a)" in text and "## The baseline: does the adaptive fuzzy DSC beat a tuned PID?" in text
    assert "### (g)" in text and "What the hysteresis quantizer costs each law" in text
    table = TB.table1_lines({}, intervals, "settled.")
    header = table[0]
    assert "LOS-PID, continuous: ours" in header and "PID: paper" not in header  # no paper column for it
    assert header.count(": paper") == 3


def test_without_the_baseline_no_baseline_section():
    rs = [r for r in rows() if r["scheme"] in SCHEMES[:3]]
    ci = T1.intervals_from_aggregate(T1.aggregate(rs, []), "hand", "hand", "comparison", 0, rs)
    text = "\n".join(R.claims_section({}, ci))
    assert "### (a)" in text and "baseline" not in text

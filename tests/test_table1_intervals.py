"""Table 1 with the intervals of a seeds campaign (issue 8): `usvuav-report --campaign` and the
campaign's own report, on a hand-written results.csv whose means and 95 % t half-widths are
computed by hand below (t_{0.975,df} from the printed table: df 1 12.7062, df 2 4.3027,
df 3 3.1824)."""

import csv
import math
from pathlib import Path

import pytest
from test_report import write_set

from usvuav_msgs_py.schemes import PAPER_SCHEMES
from usvuav_sim.analysis import claims as CL
from usvuav_sim.analysis import metric_table as MT
from usvuav_sim.analysis import paper
from usvuav_sim.analysis import report as R
from usvuav_sim.analysis import table1 as T1
from usvuav_sim.analysis import tables as TB
from usvuav_sim.campaign import report as campaign_report
from usvuav_sim.campaign import spec

ROOT = Path(__file__).resolve().parents[1]
COLS = [*T1.FIXED_COLUMNS, *T1.INDICES, *T1.DERIVED, "aborted"]

# (scheme, seed, mae_z_se_m, mae_psi_e_deg, mci_tau_u, mci_tau_r, mvc_tau_u, mvc_tau_r, tx_u, tx_r, aborted)
ROWS = [
    ("proposed", 1, 4.0, 1.5, 7.0e5, 2.5e6, 300.0, 180.0, 50, 130, False),
    ("proposed", 2, 5.0, 1.6, 7.0e5, 2.5e6, 310.0, 190.0, 52, 130, False),
    ("proposed", 3, 6.0, 1.7, 7.3e5, 2.5e6, 320.0, 200.0, 54, 133, False),
    ("static_trigger", 1, 7.0, 5.0, 7.5e5, 5.0e7, 5000.0, 2000.0, 40, 500, False),
    ("static_trigger", 2, 9.0, 6.0, 7.7e5, 6.0e7, 6000.0, "nan", 44, 520, False),
    ("static_trigger", 3, 100.0, 60.0, 1.0, 1.0, 1.0, 1.0, 1, 1, True),  # aborted: left out
    ("adaptive_fuzzy", 1, 1.0, 2.0, 7.0e5, 6.0e7, 2000.0, 8.0e4, 1701, 1701, False),
    ("adaptive_fuzzy", 2, 2.0, 2.0, 7.0e5, 6.0e7, 2000.0, 8.0e4, 1701, 1701, False),
    ("adaptive_fuzzy", 3, 3.0, 2.0, 7.0e5, 6.0e7, 2000.0, 8.0e4, 1701, 1701, False),
    ("adaptive_fuzzy", 4, 4.0, 2.0, 7.0e5, 6.0e7, 2000.0, 8.0e4, 1701, 1701, False),
]
KEYS = (
    "mae_z_se_m",
    "mae_psi_e_deg",
    "mci_tau_u",
    "mci_tau_r",
    "mvc_tau_u",
    "mvc_tau_r",
    "transmissions_tau_u",
    "transmissions_tau_r",
)

# By hand. proposed, n = 3, hw = 4.3027 s / sqrt(3):
#   z_se 4, 5, 6: mean 5, s 1, hw 2.484; psi_e 1.5..1.7: mean 1.6, s 0.1, hw 0.2484;
#   MCI tau_u 7e5, 7e5, 7.3e5: mean 7.1e5, s = sqrt(3e8) = 17320.5, hw 43027; MCI tau_r constant: hw 0;
#   MVC 300..320: mean 310, s 10, hw 24.84; 180..200: mean 190, hw 24.84;
#   tx 50, 52, 54: mean 52, s 2, hw 4.968; 130, 130, 133: mean 131, s sqrt(3), hw 4.3027.
# static_trigger, n = 2 (the aborted seed 3 left out), hw = 12.7062 s / sqrt(2):
#   z_se 7, 9: mean 8, s sqrt(2), hw 12.706; psi_e 5, 6: mean 5.5, s 0.7071, hw 6.353;
#   MCI tau_u 7.5e5, 7.7e5: mean 7.6e5, hw 1.2706e5; MCI tau_r 5e7, 6e7: mean 5.5e7, hw 6.353e7;
#   MVC tau_u 5000, 6000: mean 5500, hw 6353; MVC tau_r 2000 and nan: 2000 from one seed, no interval;
#   tx 40, 44: mean 42, hw 25.41; 500, 520: mean 510, hw 127.06.
# adaptive_fuzzy, n = 4: z_se 1..4: mean 2.5, s = sqrt(5/3) = 1.2910, hw 3.1824 * 1.2910 / 2 = 2.0542;
#   every other index constant: hw 0.
EXPECTED = {  # mean to 5 significant digits, hw rounded to 2
    "proposed": (
        "5 ± 2.5",
        "1.6 ± 0.25",
        "7.1e+05 ± 43000",
        "2.5e+06 ± 0",
        "310 ± 25",
        "190 ± 25",
        "52 ± 5",
        "131 ± 4.3",
    ),
    "static_trigger": (
        "8 ± 13",
        "5.5 ± 6.4",
        "7.6e+05 ± 1.3e+05",
        "5.5e+07 ± 6.4e+07",
        "5500 ± 6400",
        "2000 (n = 1)",
        "42 ± 25",
        "510 ± 130",
    ),
    "adaptive_fuzzy": ("2.5 ± 2.1", "2 ± 0", "7e+05 ± 0", "6e+07 ± 0", "2000 ± 0", "80000 ± 0", "1701 ± 0", "1701 ± 0"),
}
HAND = {  # (mean, hw) unrounded, for the numbers behind the strings
    ("proposed", "mae_z_se_m"): (5.0, 4.3027 / math.sqrt(3)),
    ("proposed", "mci_tau_u"): (7.1e5, 4.3027 * math.sqrt(3e8) / math.sqrt(3)),
    ("static_trigger", "mae_z_se_m"): (8.0, 12.7062),
    ("adaptive_fuzzy", "mae_z_se_m"): (2.5, 3.1824 * math.sqrt(5 / 3) / 2),
}
N_SEEDS = {"proposed": 3, "static_trigger": 2, "adaptive_fuzzy": 4}


def write_results(d: Path, rows=ROWS, campaign_yaml=True) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    with open(d / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLS)
        w.writeheader()
        for s, seed, *vals, aborted in rows:
            r = {
                "name": f"{s}__seed{seed}",
                "scheme": s,
                "seed": seed,
                "aborted": aborted,
                "path_completed": True,
                **dict(zip(KEYS, vals)),
            }
            r["transmissions_total"] = r["transmissions_tau_u"] + r["transmissions_tau_r"]
            w.writerow(r)
    if campaign_yaml:
        (d / "campaign.yaml").write_text((ROOT / "config" / "campaigns" / "table1_seeds.yaml").read_text())
    return d


def table1_columns(text: str) -> dict:
    """{header: [cell per Table 1 row]} of the table whose header starts with Index | Item."""
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("| Index | Item |"))
    header = [c.strip() for c in lines[i].strip().strip("|").split("|")]
    rows = []
    for line in lines[i + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    assert len(rows) == len(ROW_KEYS)
    return {h: [r[j] for r in rows] for j, h in enumerate(header)}


def interval_header(s: str) -> str:
    return f"{TB.title(s)}: ours, mean ± hw (95 % t, {N_SEEDS[s]} seeds)"


# the rows of the report's Table 1: the indexes, then transmissions and flip-backs per channel
ROW_KEYS = [k for _, _, k, _ in MT.TABLE1_ROWS] + [
    "transmissions_tau_u",
    "flip_backs_tau_u",
    "transmissions_tau_r",
    "flip_backs_tau_r",
]


def check_intervals(cols: dict) -> None:
    n = len(MT.TABLE1_ROWS)
    for s, want in EXPECTED.items():
        by_key = dict(zip(KEYS, want))  # an index without values in results.csv: "n/a"
        assert cols[interval_header(s)] == [by_key.get(k, "n/a") for k in ROW_KEYS], s
        assert cols[f"{TB.short(s)}: paper"][:n] == [TB.fmt_paper(paper.PAPER_TABLE1[s][k]) for k in ROW_KEYS[:n]]


def test_hand_numbers_behind_the_strings(tmp_path):
    ci = T1.load_campaign_intervals(write_results(tmp_path / "camp"), PAPER_SCHEMES)
    for (s, k), (m, hw) in HAND.items():
        got = ci.stats[s][k]
        assert got[0] == pytest.approx(m, rel=1e-12) and got[1] == pytest.approx(hw, rel=1e-4), (s, k)
        assert got[2] == N_SEEDS[s]
    assert ci.n == N_SEEDS and ci.aborted == 1 and ci.name == "table1_seeds" and ci.scenario == "comparison"
    assert ci.stats["static_trigger"]["mvc_tau_r"][2] == 1 and math.isnan(ci.stats["static_trigger"]["mvc_tau_r"][1])


def test_report_table1_with_campaign_intervals(tmp_path, capsys):
    dirs = write_set(tmp_path / "runs")
    camp = write_results(tmp_path / "camp")
    out = tmp_path / "rep"
    R.main([str(p) for p in dirs] + ["--out", str(out), "--no-run-figures", "--campaign", str(camp)])
    text = (out / "report.md").read_text()
    cols = table1_columns(text)
    check_intervals(cols)
    # our single runs stay beside them (test_report's hand-made set: MAE z_se 6, 8, 2 m)
    assert [float(cols[f"{TB.title(s)}: ours (run)"][0]) for s in PAPER_SCHEMES] == [6.0, 8.0, 2.0]
    assert cols["[42] adaptive fuzzy: ours (run)"][ROW_KEYS.index("transmissions_tau_u")].startswith("101")
    assert list(cols)[:5] == ["Index", "Item", "proposed: ours (run)", interval_header("proposed"), "proposed: paper"]
    assert "campaign `table1_seeds`" in text and "1 aborted run(s) left out" in text
    assert "Our runs (seed 1) repeat one of these seeds." in text
    assert "the campaign's base scenario is `comparison`, the runs' `synthetic`" in text


def test_report_without_campaign_keeps_its_table(tmp_path):
    dirs = write_set(tmp_path / "runs")
    rep = R.write_report(dirs, tmp_path / "rep", per_run_figures=False)
    cols = table1_columns(rep.read_text())
    assert list(cols) == ["Index", "Item"] + [
        h for s in PAPER_SCHEMES for h in (f"{TB.title(s)}: ours", f"{TB.short(s)}: paper")
    ]


def test_campaign_report_carries_table1(tmp_path):
    camp = spec.load_campaign(ROOT / "config" / "campaigns" / "table1_seeds.yaml")
    assert spec.grid_keys(camp) == [] and camp["seeds"] == list(range(1, 11))
    assert camp["schemes"] == [*PAPER_SCHEMES, "los_pid", "los_pid_hysteresis"]
    assert len(spec.expand(camp)) == 50
    rows = T1.read_results_csv(write_results(tmp_path / "camp") / "results.csv")
    for r in rows:
        r["aborted"] = r["aborted"] == "True"  # as collect_rows gives them
    agg = T1.aggregate(rows, spec.grid_keys(camp))
    text = campaign_report.write_campaign_report(camp, rows, agg, tmp_path / "campaign_report.md").read_text()
    assert "## Table 1: mean across seeds beside the paper's" in text
    cols = table1_columns(text)
    check_intervals(cols)
    assert not any(h.endswith("ours (run)") for h in cols)  # no single run here


def test_campaign_report_of_a_grid_has_no_table1(tmp_path):
    camp = spec.load_campaign(ROOT / "config" / "campaigns" / "sea_states.yaml")
    key = "plant.env.waves.hs_m"
    rows = T1.read_results_csv(write_results(tmp_path / "camp") / "results.csv")
    for i, r in enumerate(rows):
        r["aborted"] = r["aborted"] == "True"
        r[key] = (0.3, 1.0)[i % 2]
    agg = T1.aggregate(rows, [key])
    text = campaign_report.write_campaign_report(camp, rows, agg, tmp_path / "campaign_report.md").read_text()
    assert "## Table 1" not in text and "## proposed" in text


def test_missing_results_csv(tmp_path, capsys):
    dirs = write_set(tmp_path / "runs")
    (tmp_path / "empty").mkdir()
    with pytest.raises(SystemExit) as e:
        R.main([str(p) for p in dirs] + ["--out", str(tmp_path / "rep"), "--campaign", str(tmp_path / "empty")])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert f"--campaign {tmp_path / 'empty'}: no results.csv there" in err
    assert not (tmp_path / "rep" / "report.md").exists()


def test_no_rows_for_a_scheme(tmp_path):
    camp = write_results(tmp_path / "camp", [r for r in ROWS if r[0] != "adaptive_fuzzy"])
    with pytest.raises(
        ValueError,
        match=r"no rows for scheme adaptive_fuzzy; it has rows for: proposed, "
        r"static_trigger",
    ):
        T1.load_campaign_intervals(camp, PAPER_SCHEMES)
    only_aborted = write_results(tmp_path / "camp2", [r for r in ROWS if r[0] != "static_trigger" or r[-1]])
    with pytest.raises(ValueError, match=r"no completed rows \(1 aborted\) for scheme static_trigger"):
        T1.load_campaign_intervals(only_aborted, PAPER_SCHEMES)
    # through the report: the runs' schemes are what the campaign must have
    dirs = write_set(tmp_path / "runs")
    with pytest.raises(ValueError, match="no rows for scheme adaptive_fuzzy"):
        R.write_report(dirs, tmp_path / "rep", per_run_figures=False, campaign=camp)
    # a campaign with only the schemes of the runs is enough
    T1.load_campaign_intervals(camp, ("proposed",))


def test_grid_campaign_refused(tmp_path):
    d = write_results(tmp_path / "camp")
    rows = T1.read_results_csv(d / "results.csv")
    with open(d / "results.csv", "w", newline="") as f:  # a grid column: two points per scheme
        cols = [*T1.FIXED_COLUMNS, "plant.env.waves.hs_m", *T1.INDICES, *T1.DERIVED, "aborted"]
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for i, r in enumerate(rows):
            w.writerow({**r, "plant.env.waves.hs_m": (0.3, 1.0)[i % 2]})
    with pytest.raises(ValueError, match="several grid points"):
        T1.load_campaign_intervals(d, PAPER_SCHEMES)


def test_run_sh_campaign_option_needs_results_csv(tmp_path, capsys):
    """`run.sh --campaign DIR` refuses a folder without results.csv before anything runs."""
    from usvuav_sim.run import launcher

    with pytest.raises(SystemExit) as e:
        launcher.parse_args(["--scenario", "comparison", "--campaign", str(tmp_path)])
    assert e.value.code == 2
    assert "no results.csv" in capsys.readouterr().err
    (tmp_path / "results.csv").write_text("run_id\n")
    assert launcher.parse_args(["--campaign", str(tmp_path)]).campaign == tmp_path


def test_claims_by_intervals_count_only_where_they_are_apart():
    """A comparison holds when the proposed interval lies wholly below the other's, fails when
    wholly above, and leaves the claim open when they overlap."""
    ci = T1.CampaignIntervals(source="x", name="c", n={"proposed": 10, "static_trigger": 10, "adaptive_fuzzy": 10})
    ci.stats = {
        "proposed": {"settled.mae_z_se_m": (5.0, 0.5, 10), "settled.mae_psi_e_deg": (1.0, 0.1, 10)},
        "static_trigger": {"settled.mae_z_se_m": (6.0, 0.4, 10), "settled.mae_psi_e_deg": (2.0, 0.1, 10)},
        "adaptive_fuzzy": {"settled.mae_z_se_m": (4.0, 0.2, 10), "settled.mae_psi_e_deg": (1.05, 0.1, 10)},
    }
    assert CL.compare_ci(ci, "mae_z_se_m", "proposed", "static_trigger")[1] is True  # 5.5 < 5.6
    assert CL.compare_ci(ci, "mae_z_se_m", "proposed", "adaptive_fuzzy")[1] is False  # 4.5 > 4.2
    text, ok = CL.compare_ci(ci, "mae_psi_e_deg", "proposed", "adaptive_fuzzy")
    assert ok is None and "intervals overlap" in text
    cs = {c.letter: c for c in CL.claims({"proposed": {}, "static_trigger": {}}, ci, "settled.")}
    assert cs["a"].verdict == "holds"  # z_se and psi_e below [41], intervals apart
    assert cs["f"].verdict == "cannot be judged"  # psi_e against [42]: they overlap

"""The results pages (docs/results/), written from what the runs wrote: no number on them is typed.

``pages(out_dir, mission=RUN_DIR, campaigns=[CAMPAIGN_DIR, ...], envelope=[CAMPAIGN_DIR, ...])`` writes

- ``mission.md``: the run's metrics tables (metrics.json, the same tables as its report) and its
  figures (Fig. 5 to 8, copied from its report/ folder);
- ``<campaign>.md`` per campaign: its ``campaign_report.md`` (Table 1 with 95 % intervals, the claims
  judged on them, the grid tables, the Pareto front) with its figures;
- ``envelope.md`` from the fault envelope's campaigns (``campaign.envelope``), when given: its figure
  and its table;
- ``bench.md`` from a bench.json (``./scripts/bench.sh``), when given: the benchmark's table;
- ``index.md``: what each page is and the command that made its source.

Every page is stamped with the commit of the code that wrote it and the date, and says which
command rewrites it. Pure apart from the files it reads and writes.
"""

from __future__ import annotations

import datetime as dt
import json
import re
import shutil
import subprocess
from pathlib import Path

from usvuav_sim.analysis.runs import read_metrics
from usvuav_sim.analysis.tables import uav_metrics_lines, usv_metrics_lines

RUN_FIGURES = ("fig5_trajectories", "fig6_errors", "fig7_usv_inputs", "fig8_uav_inputs")


def commit_of(path: Path) -> str:
    """The commit of the git checkout holding ``path`` (short hash, "+changes" when its src/ or
    config/ differ from it), or "unknown" outside a checkout."""
    try:
        run = dict(cwd=path, capture_output=True, text=True, timeout=30)
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], **run)
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "--no-optional-locks", "status", "--porcelain", "--", ":/src", ":/config"], **run
        )
        return head.stdout.strip() + ("+changes" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def stamp(command: str, commit: str, date: str) -> list[str]:
    return [
        f"<!-- Written by `{command}`; do not edit by hand: rerun it. -->",
        "",
        f"*Written on {date} from the code at commit `{commit}` by `usvuav-docs results` "
        "([how to rewrite it](../contributing.md#generated-pages)).*",
        "",
    ]


def _demote(lines: list[str]) -> list[str]:
    """Headings one level down (a campaign report's # becomes the page's ##), code blocks left alone."""
    out, fence = [], False
    for ln in lines:
        if ln.startswith("```"):
            fence = not fence
        out.append("#" + ln if not fence and ln.startswith("#") else ln)
    return out


def mission_page(run_dir: Path, img: Path, command: str, commit: str, date: str) -> str:
    m = read_metrics(run_dir / "metrics.json")
    lines = [f"# The `{m.get('scenario', '?')}` run, seed {m.get('seed', '?')}", ""]
    lines += stamp(command, commit, date)
    lines += [
        f"Scheme `{m.get('scheme')}` (ship law `{(m.get('laws') or {}).get('usv')}`, drone law "
        f"`{(m.get('laws') or {}).get('uav')}`); {m.get('steps')} steps, {m.get('sim_time_s', 0):.1f} s of sim "
        f"time, {m.get('wall_time_s', 0):.0f} s wall ({m.get('mode', 'processes')})."
        + (f" **Aborted**: {m.get('reason')}." if m.get("aborted") else ""),
        "",
    ]
    lines += usv_metrics_lines(m["usv"])
    if m.get("uav"):
        lines += uav_metrics_lines(m["uav"])
    lines += [""]
    for fig in RUN_FIGURES:
        src = run_dir / "report" / f"{fig}.png"
        if src.is_file():
            shutil.copyfile(src, img / f"mission_{fig}.png")
            lines += [f"![{fig}](img/mission_{fig}.png)", ""]
    return "\n".join(lines).rstrip() + "\n"


def page_name(camp_dir) -> str:
    """A campaign folder's page name: its own name, made safe for a file and a link."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", Path(camp_dir).name)


def campaign_page(camp_dir: Path, img: Path, command: str, commit: str, date: str) -> tuple[str, str]:
    """(name, page) of a campaign folder: its report with its figures."""
    report = (camp_dir / "campaign_report.md").read_text().splitlines()
    title = report[0].lstrip("# ").strip() if report else camp_dir.name
    name = page_name(camp_dir)
    lines = [f"# {title}", ""] + stamp(command, commit, date) + _demote(report[1:])
    for png in sorted(camp_dir.glob("*.png")):
        shutil.copyfile(png, img / f"{name}_{png.name}")
        lines += ["", f"![{png.stem}](img/{name}_{png.name})"]
    return name, "\n".join(lines).rstrip() + "\n"


def envelope_page(camp_dirs: list, img: Path, command: str, commit: str, date: str) -> str:
    """The fault envelope (``campaign.envelope``) of its campaigns: the figure and its table."""
    from usvuav_sim.analysis.table1 import read_results_csv
    from usvuav_sim.campaign import envelope as E

    envelopes = [E.envelope(read_results_csv(Path(d) / "results.csv")) for d in camp_dirs]
    E.plot(envelopes, img / "envelope.png")
    names = ", ".join(f"`{Path(d).name}`" for d in camp_dirs)
    lines = ["# The fault envelope", ""] + stamp(command, commit, date)
    lines += [
        f"The Section 5.1 mission through a faulty link, one fault axis per campaign ({names}; both drone",
        "laws, the cells mean ± half-width of the 95 % t interval over the seeds). A run succeeds when the",
        f"ship completes the path, the drone's tilt stays within {E.MAX_TILT_DEG:g} deg and it meets the ship",
        f"within {E.RENDEZVOUS_M:g} m. Then the share of runs in which a controller's raw command reached",
        "its limit on a step (during an outage the controllers, which do not know the link is down, may ask",
        "for commands no actuator receives), and the share that succeeded with no raw command at its limit",
        "(the figure's dotted lines).",
        "",
        E.table(envelopes).rstrip(),
        "",
        "![envelope](img/envelope.png)",
    ]
    return "\n".join(lines) + "\n"


def pages(
    out_dir,
    mission=None,
    campaigns=(),
    command: str = "usvuav-docs results",
    repo: Path | None = None,
    bench_json=None,
    envelope=(),
) -> list[Path]:
    """Write the results pages into ``out_dir`` (module docstring); returns the files written."""
    out = Path(out_dir)
    img = out / "img"
    img.mkdir(parents=True, exist_ok=True)
    commit = commit_of(repo or Path(__file__).resolve().parent)  # an installed copy: the cwd's checkout
    if commit == "unknown":
        commit = commit_of(Path.cwd())
    date = dt.date.today().isoformat()
    written, index = [], []
    if mission:
        p = out / "mission.md"
        p.write_text(mission_page(Path(mission), img, command, commit, date))
        written.append(p)
        index.append(f"| [The mission, one seed](mission.md) | `{Path(mission).name}` |")
    names = [page_name(c) for c in campaigns]
    clash = sorted({n for n in names if names.count(n) > 1 or n in ("index", "mission")})
    if clash:
        raise ValueError(f"campaign folders named {', '.join(clash)}: their pages would overwrite others; rename them")
    for c in campaigns:
        name, text = campaign_page(Path(c), img, command, commit, date)
        p = out / f"{name}.md"
        p.write_text(text)
        written.append(p)
        index.append(f"| [{text.splitlines()[0].lstrip('# ')}]({name}.md) | `{Path(c).name}` |")
    if envelope:
        p = out / "envelope.md"
        p.write_text(envelope_page(list(envelope), img, command, commit, date))
        written.append(p)
        index.append(f"| [The fault envelope](envelope.md) | {', '.join(f'`{Path(c).name}`' for c in envelope)} |")
    if bench_json:
        from . import bench

        p = out / "bench.md"
        p.write_text(bench.page(json.loads(Path(bench_json).read_text()), command, stamp(command, commit, date)))
        written.append(p)
        index.append(f"| [Benchmark](bench.md) | `{Path(bench_json).name}` |")
    head = ["# Results", ""] + stamp(command, commit, date)
    head += [
        "What the current code gives, beside the paper's numbers where it has them. Each page is a run's",
        "or a campaign's own output: a campaign's cells are the mean ± half-width of the 95 % t",
        "interval over its seeds, and a claim holds only where the intervals hold it.",
        "",
        "| page | from |",
        "|---|---|",
        *index,
    ]
    p = out / "index.md"
    p.write_text("\n".join(head) + "\n")
    return [p, *written]

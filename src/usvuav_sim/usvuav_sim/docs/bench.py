"""The benchmark page (docs/results/bench.md), written from a bench.json (``./scripts/bench.sh``): the
table bench.sh prints, as Markdown, and the details of each block below it, with the machine, the
versions and the settings the numbers were taken with. No number on it is typed."""

from __future__ import annotations

import io
from contextlib import redirect_stdout

from usvuav_sim.analysis.tables import md_table
from usvuav_sim.bench import table


def page(r: dict, command: str, stamp_lines: list[str]) -> str:
    """The page's Markdown from bench.json's results ``r``."""
    m, v = r.get("machine") or {}, r.get("versions") or {}
    rows = table._rows(r)
    buf = io.StringIO()
    with redirect_stdout(buf):
        table.print_details(r)
    details = buf.getvalue().strip()
    lines = ["# Benchmark", "", *stamp_lines]
    lines += [
        f"Measured with `./scripts/bench.sh` on {m.get('cores', '?')} cores ({m.get('cpu_model', '?')}, "
        f"{m.get('mem_total_mb', '?')} MB), load average at the start "
        f"{' / '.join(f'{x:.2f}' for x in m.get('loadavg_at_start') or ()) or '?'} (1, 5, 15 min); "
        + ", ".join(f"{k} {val}" for k, val in v.items() if val)
        + ". This machine's speed drifts by tens of per cent from day to day: compare the ratios, "
        "which each run takes within itself, not the rates. Where a step's time goes and what was "
        "tried: [Performance](../performance.md).",
        "",
    ]

    def cells(row):
        return [str(c).replace("|", "\\|") for c in row]

    lines += md_table(cells(rows[0]), [cells(x) for x in rows[1:]])
    if details:
        lines += ["", "What each block measured beside its row (bench.sh's own output):", "", "```text", details, "```"]
    return "\n".join(lines).rstrip() + "\n"

"""`usvuav-scenario`: a mission of one's own, written and checked before anything starts.

- ``new --waypoints "0,0 600,0 900,400" [--drone] --out FILE``: a commented scenario on that path: the
  ship at W_1 heading along the first leg, the drone (``--drone``) on the ship and its separation
  window on the longest leg (`drone_window`), each key set with its meaning and range from the schema,
  and the keys a user reaches for next, commented out, at their defaults. The file is checked as
  ``run.sh --check`` checks it before it is written: what it writes runs.
- ``check FILE [--schemes A,B]``: ``run.sh --check``: every check a node would make at its start,
  nothing started.

A refused path or file ends the command with one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import textwrap
from pathlib import Path

import yaml

from usvuav_msgs_py.params import ConfigError, load_config, node_schema
from usvuav_sim.run.system import load_system_config

WINDOW_MARGIN = 0.15  # the window keeps this share of its leg clear at each end (room for the turns)
ROUND_M = 10.0  # the window's numbers are rounded down to this [m]


def parse_waypoints(text: str) -> list[tuple[float, float]]:
    """``"x1,y1 x2,y2 ..."`` -> [(x1, y1), ...]: at least two points, finite, no two consecutive alike."""
    pts = []
    for i, item in enumerate(text.replace(";", " ").split(), start=1):
        parts = item.split(",")
        try:
            x, y = (float(v) for v in parts)
        except ValueError:
            raise ValueError(f"--waypoints: W_{i} = {item!r} is not allowed: must be x,y in m (e.g. 600,0)") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"--waypoints: W_{i} = {item!r} is not allowed: must be finite")
        if pts and (x, y) == pts[-1]:
            raise ValueError(
                f"--waypoints: W_{i - 1} and W_{i} are both ({x:g}, {y:g}): consecutive waypoints must differ"
            )
        pts.append((x, y))
    if len(pts) < 2:
        raise ValueError(f"--waypoints: {len(pts)} point(s) given: a path needs at least two, e.g. \"0,0 600,0\"")
    return pts


def _eq15_speed(l_a: float, l_w: float, r_turn: float, u_d: float) -> float:
    """eq (15): the LVA's speed on a straight window's detour, 2 L_a + L_w + (2 pi - 8) r_turn over L_w / u_sl."""
    return (2.0 * l_a + l_w + (2.0 * math.pi - 8.0) * r_turn) / (l_w / u_d)


def drone_window(pts, guidance_defaults: dict) -> dict:
    """The separation window on the path's longest leg: W_start and W_end WINDOW_MARGIN of the leg inside
    its ends, L_a the defaults' but no larger than keeps eq (15)'s detour speed at the defaults' (the
    paper mission's 4.9 m/s), W_set 60 % of L_w; the keys ``uav.w_start_s_m`` ... and the leg (1-based)."""
    g = guidance_defaults
    legs = [math.dist(a, b) for a, b in zip(pts, pts[1:])]
    i = max(range(len(legs)), key=legs.__getitem__)
    cum = sum(legs[:i])
    u_d, r = g["usv.u_d"], g["uav.r_turn_m"]
    u_max = _eq15_speed(g["uav.l_a_m"], g["uav.w_end_s_m"] - g["uav.w_start_s_m"], r, u_d)
    down = lambda v: math.floor(v / ROUND_M) * ROUND_M  # noqa: E731
    w_start = down(cum + WINDOW_MARGIN * legs[i])
    w_end = down(cum + (1.0 - WINDOW_MARGIN) * legs[i])
    l_w = w_end - w_start
    l_a = min(g["uav.l_a_m"], down((u_max * l_w / u_d - l_w - (2.0 * math.pi - 8.0) * r) / 2.0))
    w_set = down(0.6 * l_w)
    # L_a >= 2 r_turn (its two corners) at that speed: L_w (u_max / u_d - 1) >= (2 pi - 4) r_turn
    need = (2.0 * math.pi - 4.0) * r / (u_max / u_d - 1.0) / (1.0 - 2.0 * WINDOW_MARGIN)
    if l_a < 2.0 * r or w_set <= 0.0:
        raise ValueError(
            f"--drone: the longest leg (leg {i + 1}, W_{i + 1} -> W_{i + 2}, {legs[i]:.0f} m) is too short "
            f"for the drone's separation window: a leg of at least {need:.0f} m is needed (r_turn_m = "
            f"{r:g} m), or leave the drone out"
        )
    return {
        "leg": i + 1,
        "leg_m": legs[i],
        "uav.w_start_s_m": w_start,
        "uav.w_end_s_m": w_end,
        "uav.l_a_m": l_a,
        "uav.w_set_m": w_set,
        "u_al": _eq15_speed(l_a, l_w, r, u_d),
    }


def _comment(spec, extra: str = "", indent: int = 0) -> str:
    """The schema's meaning and range of a key as comment lines (wrapped; the first one unindented)."""
    text = f"{spec.description}; {spec.allowed()}" + (f". {extra}" if extra else "")
    return f"\n{' ' * indent}".join(textwrap.wrap(text, 100 - indent, initial_indent="# ", subsequent_indent="#   "))


def _flow(v) -> str:
    return yaml.safe_dump(v, default_flow_style=True, width=10_000).strip()


def scenario_text(pts, drone: bool, command: str) -> str:
    """The commented scenario file of path ``pts`` (the drone on board with ``drone``)."""
    cfg = load_config()  # the defaults: what every key not set here takes
    g, pl = cfg["guidance"], cfg["plant"]
    gs, ps = node_schema("guidance", g), node_schema("plant", pl)
    psi = math.degrees(math.atan2(pts[1][1] - pts[0][1], pts[1][0] - pts[0][0]))
    ship = [pts[0][0], pts[0][1], round(psi, 3), 0.0, 0.0, 0.0]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    length = sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))
    out = [
        f"# A mission of one's own: {len(pts)} waypoints, {length:.0f} m"
        + (", the drone on board" if drone else ", the ship alone")
        + ".",
        f"# Written by: {command}",
        "# Check it (nothing starts):  ./scripts/run.sh --scenario THIS_FILE --check",
        "# Run it:                     ./scripts/run.sh --scenario THIS_FILE",
        "# Every key not set here takes its value from config/defaults.yaml (the paper's); a key set",
        "# wrong is refused before start, with the file, the key and what is allowed.",
        "scenario:",
        f"  description: {json.dumps(f'{len(pts)} waypoints, {length:.0f} m' + (', with the drone' if drone else ''))}",
        "/**:",
        "  ros__parameters:",
        f"    {_comment(ps['uav_enabled'], indent=4)}",
        f"    uav_enabled: {str(drone).lower()}",
        f"    {_comment(ps['seed'], indent=4)}",
        f"    seed: {pl['seed']}",
        "plant:",
        "  ros__parameters:",
        f"    {_comment(ps['max_steps'], indent=4)}",
        "    max_steps: 0",
        "    usv:",
        f"      {_comment(ps['usv.initial_state'], 'Here: at W_1, heading along the first leg', indent=6)}",
        f"      initial_state: {_flow(ship)}",
    ]
    if drone:
        c, s = math.cos(math.radians(psi)), math.sin(math.radians(psi))
        uav = [round(pts[0][0] + 3.0 * c, 3), round(pts[0][1] + 3.0 * s, 3), 0.0, 0.0, 0.0, round(psi, 3)]
        here = "Here: on the ship, 3 m ahead of its start (at most guidance.uav.start_max_m from its accompany point)"
        out += [
            "    uav:",
            f"      {_comment(ps['uav.initial_state'], here, indent=6)}",
            f"      initial_state: {_flow(uav)}",
        ]
    out += [
        "    env:",
        "      waves:",
        f"        {_comment(ps['env.waves.enabled'], 'The paper mission: true', indent=8)}",
        f"        enabled: {str(pl['env.waves.enabled']).lower()}",
        "      wind:",
        f"        {_comment(ps['env.wind.enabled'], 'The paper mission: true', indent=8)}",
        f"        enabled: {str(pl['env.wind.enabled']).lower()}",
        "guidance:",
        "  ros__parameters:",
        "    usv:",
        f"      {_comment(gs['usv.waypoints_x'], indent=6)}",
        f"      waypoints_x: {_flow(xs)}",
        f"      {_comment(gs['usv.waypoints_y'], indent=6)}",
        f"      waypoints_y: {_flow(ys)}",
        f"      {_comment(gs['usv.u_d'], indent=6)}",
        f"      u_d: {g['usv.u_d']:g}",
        f"      {_comment(gs['usv.join_max_m'], indent=6)}",
        f"      join_max_m: {g['usv.join_max_m']:g}",
    ]
    if drone:
        w = drone_window(pts, g)
        out += [
            "    uav:",
            f"      # the separation window (Section 3.2) on leg {w['leg']} (W_{w['leg']} -> W_{w['leg'] + 1}, "
            f"{w['leg_m']:.0f} m), the longest;",
            f"      # eq (15) gives the drone u_al = {w['u_al']:.2f} m/s on its detour (the paper mission's: "
            f"{_eq15_speed(g['uav.l_a_m'], g['uav.w_end_s_m'] - g['uav.w_start_s_m'], g['uav.r_turn_m'], g['usv.u_d']):.2f})",
        ]
        for k in ("uav.w_start_s_m", "uav.w_end_s_m", "uav.l_a_m", "uav.w_set_m"):
            out += [f"      {_comment(gs[k], indent=6)}", f"      {k[4:]}: {w[k]:g}"]
        for k in ("uav.side", "uav.z_set_m", "uav.r_turn_m", "uav.start_max_m"):
            v = g[k]
            out += [
                f"      {_comment(gs[k], indent=6)}",
                f"      {k[4:]}: {v if isinstance(v, str) else format(v, 'g')}",
            ]
    return "\n".join(out) + "\n"


def new(args) -> int:
    pts = parse_waypoints(args.waypoints)
    out = Path(args.out)
    if out.suffix not in (".yaml", ".yml"):
        raise ValueError(f"--out {out}: a scenario is a .yaml file")
    if out.exists() and not args.force:
        raise ValueError(f"--out {out}: the file exists (--force to overwrite it)")
    command = (
        f"usvuav-scenario new --waypoints {shlex.quote(args.waypoints)}"
        + (" --drone" if args.drone else "")
        + f" --out {out}"
    )
    text = scenario_text(pts, args.drone, command)
    tmp = out.with_name(out.name + ".check.yaml")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp.write_text(text)
    try:
        cfg = load_system_config(str(tmp))  # what run.sh --check does: every check before start
    except ConfigError as e:
        raise ValueError(str(e).replace(str(tmp), str(out))) from None
    finally:
        tmp.unlink()
    out.write_text(text)
    steps = cfg["plant"]["max_steps"]
    print(
        f"usvuav-scenario: wrote {out} ({len(pts)} waypoints, at most {steps} steps = "
        f"{steps * cfg['plant']['control_period_s']:.0f} s sim); run it: ./scripts/run.sh --scenario {out}",
        file=sys.stderr,
    )
    return 0


def check(args) -> int:
    from usvuav_sim.run.launcher import load_variants

    args.schemes = getattr(args, "schemes", None)
    schemes, variants = load_variants(args, {})
    print(
        f"usvuav-scenario: {args.scenario}: valid, nothing started ({len(variants)} run(s)"
        + (f": {', '.join(schemes)}" if schemes else "")
        + ")",
        file=sys.stderr,
    )
    return 0


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="usvuav-scenario", description="Write or check a scenario of your own.")
    sub = ap.add_subparsers(dest="verb", required=True)
    p_new = sub.add_parser("new", help="write a commented scenario on a path of your own")
    p_new.add_argument("--waypoints", required=True, help='the path, "x1,y1 x2,y2 ..." in m, e.g. "0,0 600,0 900,400"')
    p_new.add_argument("--drone", action="store_true", help="the drone on board, its window on the longest leg")
    p_new.add_argument("--out", required=True, help="the scenario file to write (.yaml)")
    p_new.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p_check = sub.add_parser("check", help="every check run.sh makes before start, nothing started")
    p_check.add_argument("scenario", help="a scenario file or the name of a shipped one")
    p_check.add_argument("--schemes", help="the schemes to check it with (default: the scenario's)")
    args = ap.parse_args(argv)
    try:
        sys.exit(new(args) if args.verb == "new" else check(args))
    except (ConfigError, ValueError) as e:
        print(f"usvuav-scenario: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()

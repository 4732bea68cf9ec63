"""The shipped Foxglove layout (config/foxglove/usvuav.json), built with foxglove-sdk's typed
layout model (`foxglove.layouts`: every panel setting is a typed field) and written in the
format the Foxglove app imports (Layouts -> Import from file; the SDK's own examples ship the
same): panel configurations by id (``configById``) and the split tree (``layout``).

``python -m usvuav_sim.viz.layout [FILE]`` writes it (default: the config folder's copy);
tests/test_viz.py checks that the shipped file is what this module builds.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from usvuav_msgs_py import topics

# the 3D scene: the vehicles' and the virtual leaders' poses, the planned path and its markers
_POSES = {
    topics.USV_POSE: "#1f77b4",
    topics.USV_REF_POSE: "#aec7e8",
    topics.UAV_POSE: "#d62728",
    topics.UAV_REF_POSE: "#ff9896",
}


def _t(name: str) -> str:
    return topics.resolve(name)


def build_layout():
    """The layout: 3D scene left; right, top to bottom: z_se and psi_e, tau_u and tau_r raw
    against delivered (the quantizer's staircase), the drone's phase, the link's statistics."""
    import foxglove.layouts as fl

    three_d = fl.ThreeDeePanel(
        title="ship, drone, LVS and LVA, path and detour",
        config=fl.ThreeDeeConfig(
            follow_tf=topics.MAP_FRAME,
            fixed_frame=topics.MAP_FRAME,
            follow_mode="follow-none",
            topics={
                **{
                    _t(t): fl.BaseRendererPoseTopicSettings(
                        visible=True, type="arrow", color=c, arrow_scale=(40.0, 8.0, 8.0)
                    )
                    for t, c in _POSES.items()
                },
                _t(topics.USV_PATH): fl.BaseRendererPosesTopicSettings(
                    visible=True, type="line", line_width=3.0, gradient=("#7f7f7fff", "#7f7f7fff")
                ),
                _t(topics.GUIDANCE_MARKERS): fl.BaseRendererRosMarkerTopicSettings(visible=True),
            },
        ),
    )

    def plot(title: str, series, y_label: str):
        """A plot of (message path, label[, "step"]) series against their header stamps."""
        return fl.PlotPanel(
            title=title,
            config=fl.PlotConfig(
                paths=[
                    fl.PlotSeries(
                        value=v,
                        label=label,
                        enabled=True,
                        timestamp_method="headerStamp",
                        line_interpolation=(rest[0] if rest else "linear"),
                    )
                    for v, label, *rest in series
                ],
                y_axis_label=y_label,
                show_legend=True,
                legend_display="top",
            ),
        )

    errors = _t(topics.USV_ERRORS)
    tracking = plot(
        "tracking errors",
        [
            (f"{errors}.vector.x", "z_se [m] (eq 16)"),
            (f"{errors}.vector.y", "psi_se [rad] (eq 30)"),
            (f"{errors}.vector.z", "psi_s - psi_sl [rad] (eq 17)"),
        ],
        "m, rad",
    )
    raw, cmd = _t(topics.USV_CMD_RAW), _t(topics.USV_CMD)
    tau_u = plot(
        "tau_u: controller against delivered",
        [(f"{raw}.wrench.force.x", "tau_u raw [N]"), (f"{cmd}.wrench.force.x", "tau_u delivered [N]", "step")],
        "N",
    )
    tau_r = plot(
        "tau_r: controller against delivered",
        [(f"{raw}.wrench.torque.z", "tau_r raw [N m]"), (f"{cmd}.wrench.torque.z", "tau_r delivered [N m]", "step")],
        "N m",
    )
    status = _t(topics.GUIDANCE_STATUS)
    phase = fl.StateTransitionsPanel(
        title="drone phase",
        config=fl.StateTransitionsConfig(
            paths=[
                fl.StateTransitionsSeries(
                    value=f'{status}.status[0].values[:]{{key=="phase"}}.value',
                    label="phase",
                    enabled=True,
                    timestamp_method="headerStamp",
                )
            ]
        ),
    )
    link = fl.DiagnosticsDetailPanel(
        title="link: transmissions",
        config=fl.DiagnosticsDetailConfig(
            topic_to_render=_t(topics.DIAGNOSTICS), selected_name="quantizer_channel", selected_hardware_id=""
        ),
    )
    right = fl.SplitContainer(
        direction="column",
        items=[
            fl.SplitItem(proportion=1, content=tracking),
            fl.SplitItem(proportion=1, content=tau_u),
            fl.SplitItem(proportion=1, content=tau_r),
            fl.SplitItem(proportion=0.5, content=phase),
            fl.SplitItem(proportion=1, content=link),
        ],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[fl.SplitItem(proportion=3, content=three_d), fl.SplitItem(proportion=2, content=right)],
        )
    )


# the app's panel ids of the typed model's panel types
_APP_PANEL = {
    "ThreeDee": "3D",
    "Plot": "Plot",
    "StateTransitions": "StateTransitions",
    "DiagnosticsDetail": "DiagnosticStatusPanel",
}


def app_layout(layout) -> dict:
    """``layout`` (a foxglove.layouts.Layout of panels in splits) in the app's import format:
    each panel's config under an id "<panel>!<n>" (its title as ``foxglovePanelTitle``), the
    splits as the binary tree of ``first``/``second``/``direction``/``splitPercentage``."""
    configs: dict = {}

    def node(item: dict):
        if item["type"] == "panel":
            pid = f"{_APP_PANEL[item['panelType']]}!usvuav{len(configs) + 1}"
            configs[pid] = dict(
                item.get("config", {}), **({"foxglovePanelTitle": item["title"]} if item.get("title") else {})
            )
            return pid
        items = item["items"]
        if len(items) == 1:
            return node(items[0]["content"])
        first, rest = items[0], items[1:]
        total = sum(i["proportion"] for i in items)
        head = node(first["content"])  # (numbered in reading order)
        second = node({"type": "split", "direction": item["direction"], "items": rest})
        return {
            "first": head,
            "second": second,
            "direction": item["direction"],
            "splitPercentage": round(100.0 * first["proportion"] / total, 3),
        }

    tree = node(json.loads(layout.to_json())["content"])
    return {
        "configById": configs,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1.0},
        "layout": tree,
    }


def layout_json() -> str:
    """The layout as the shipped file holds it (indented, one trailing newline)."""
    return json.dumps(app_layout(build_layout()), indent=2) + "\n"


def shipped_layout_path() -> Path:
    from usvuav_msgs_py.params import config_dir

    return config_dir() / "foxglove" / "usvuav.json"


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else shipped_layout_path()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(layout_json())
    print(f"layout written to {out}", file=sys.stderr)


if __name__ == "__main__":
    main()

"""The house: imports go one way, no module imports another in a circle, and each package.xml
declares what its package imports (read from the sources, not from a list kept by hand)."""

import ast
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest
from conftest import ROOT

PACKAGES = ("usvuav_msgs_py", "usvuav_guidance", "usvuav_control", "usvuav_sim")
# a package may import those below it only: run -> analysis -> control -> guidance -> msgs_py
PACKAGE_RANK = {p: i for i, p in enumerate(PACKAGES)}
# inside usvuav_sim: nodes, tools -> bag -> plant, viz; analysis -> bag; run -> everything below it;
# bench -> everything below it; docs -> everything (nothing imports docs)
SIM_LAYERS = {
    "plant": 0,
    "viz": 0,
    "bag": 1,
    "nodes": 2,
    "tools": 2,
    "analysis": 3,
    "run": 4,
    "campaign": 5,
    "bench": 6,
    "docs": 7,
}
# inside usvuav_control: nodes -> factories -> interfaces; laws, links (apart from each other), heading, tracking
CONTROL_LAYERS = {"laws": 0, "links": 0, "heading": 0, "tracking": 0, "interfaces": 1, "factories": 2, "nodes": 3}
# import name -> the rosdep key a full ROS install resolves (pip-only libraries: the -pip keys)
ROSDEP = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "scipy": "python3-scipy",
    "rosbags": "python3-rosbags-pip",
    "mcap": "python3-mcap-pip",
    "dask": "python3-dask-pip",
    "distributed": "python3-distributed-pip",
    "foxglove": "python3-foxglove-sdk-pip",
    "websockets": "python3-websockets",
    "cryptography": "python3-cryptography",
}


def modules():
    """{dotted name: (package, file)} of every module of the four packages."""
    out = {}
    for pkg in PACKAGES:
        base = ROOT / "src" / pkg
        for f in sorted((base / pkg).rglob("*.py")):
            parts = f.relative_to(base).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            out[name] = (pkg, f)
    return out


def imports_of(name: str, f) -> set:
    """Absolute names of everything ``f`` imports (relative imports resolved; a `from X import m`
    of a submodule m counts as X.m), at any depth (function bodies too)."""
    mods = modules()
    package = name if f.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(f.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                target = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for a in node.names:
                out.add(f"{target}.{a.name}" if f"{target}.{a.name}" in mods else target)
    return out


def graph():
    mods = modules()
    return {n: {t for t in imports_of(n, f) if t in mods and t != n} for n, (_, f) in mods.items()}


def test_no_import_cycle():
    edges = graph()
    state, stack = {}, []

    def visit(v):
        state[v] = "open"
        stack.append(v)
        for w in sorted(edges[v]):
            if state.get(w) == "open":
                cycle = stack[stack.index(w) :] + [w]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if w not in state:
                visit(w)
        stack.pop()
        state[v] = "done"

    for v in sorted(edges):
        if v not in state:
            visit(v)


def test_imports_go_one_way():
    bad = []
    for src, targets in graph().items():
        for dst in targets:
            a, b = src.split(".")[0], dst.split(".")[0]
            if PACKAGE_RANK[b] > PACKAGE_RANK[a]:
                bad.append(f"{src} -> {dst} (package {a} must not import {b})")
            for pkg, layers in (("usvuav_sim", SIM_LAYERS), ("usvuav_control", CONTROL_LAYERS)):
                if a == b == pkg and src.count(".") and dst.count("."):
                    la, lb = src.split(".")[1], dst.split(".")[1]
                    if la in layers and lb in layers and la != lb and layers[lb] >= layers[la]:
                        bad.append(f"{src} -> {dst} ({pkg}.{la} must not import {pkg}.{lb})")
    assert not bad, "\n".join(bad)


def test_usvuav_control_is_in_layers():
    loose = [n for n in modules() if n.startswith("usvuav_control.") and n.split(".")[1] not in CONTROL_LAYERS]
    assert not loose, f"modules outside laws/, links/, nodes/ and the interfaces, factories: {loose}"


def test_usvuav_sim_is_in_layers():
    loose = [n for n in modules() if n.startswith("usvuav_sim.") and n.split(".")[1] not in SIM_LAYERS]
    assert not loose, (
        f"modules outside plant/, bag/, nodes/, tools/, analysis/, run/, campaign/, bench/, docs/: {loose}"
    )


@pytest.mark.parametrize("pkg", PACKAGES)
def test_package_xml_declares_every_import(pkg):
    declared = {
        e.text.strip()
        for e in ET.parse(ROOT / "src" / pkg / "package.xml").getroot()
        if e.tag in ("depend", "exec_depend")
    }
    needed = set()
    for name, (p, f) in modules().items():
        if p != pkg:
            continue
        for imp in imports_of(name, f):
            top = imp.split(".")[0]
            if not top or top in sys.stdlib_module_names or top == "__future__" or top == pkg:
                continue
            needed.add(ROSDEP.get(top, top))
    missing = sorted(needed - declared)
    assert not missing, f"src/{pkg}/package.xml lacks exec_depend for {missing}"


@pytest.mark.parametrize("order", ["sorted", "reversed"])
def test_every_module_imports_in_any_order(order):
    names = sorted(modules())
    if order == "reversed":
        names.reverse()
    code = f"import importlib\nfor n in {names!r}:\n    importlib.import_module(n)\n"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]

"""Types checked everywhere: the shipped scenarios mutated at random leaves (a word for a number, a list
for a scalar, a mapping, NaN, a misspelt key, a bool as a word, a negative where only positives make
sense) are each refused in one line naming the file, within a second; and through run.sh --check, with
exit code 2 and no traceback. Derandomized: the same cases every run."""

import copy
import math
import os
import subprocess
import sys
import time

import pytest
import yaml
from conftest import ROOT, free_domain_id
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from usvuav_msgs_py.params import ConfigError, known_params
from usvuav_msgs_py.schema import SHARED
from usvuav_sim.run.system import load_system_config

SCENARIOS = sorted((ROOT / "config" / "scenarios").glob("*.yaml"))


def leaves(data: dict) -> list:
    """(node, key path in the file, flat key) of every parameter a scenario file sets."""
    out = []
    for node, body in data.items():
        if node == "scenario" or not isinstance(body, dict):
            continue
        params = body.get("ros__parameters") or {}

        def walk(d, path):
            for k, v in d.items():
                if isinstance(v, dict):
                    walk(v, path + (k,))
                else:
                    out.append((node, path + (k,)))

        walk(params, ())
    return out


def spec_of(node: str, path: tuple):
    key = ".".join(path)
    return SHARED[key] if node == "/**" else known_params(node)[key]


def mutations(spec) -> list:
    """The mutations that make a value of ``spec`` wrong (a word is a fine value of a free string)."""
    out = ["mapping", "misspell"]
    if spec.kind in ("float", "int"):
        out += ["word", "list", "nan", "bool"]
        if spec.lo >= 0.0:
            out.append("negative")
    elif spec.kind == "bool":
        out += ["word", "list", "bool_word"]
    elif spec.kind == "float_array":
        out += ["word", "nan"]
    elif spec.kind == "str" and spec.choices:
        out += ["word", "list"]
    return out


def mutate(data: dict, node: str, path: tuple, how: str) -> dict:
    d = copy.deepcopy(data)
    parent = d[node]["ros__parameters"]
    for k in path[:-1]:
        parent = parent[k]
    leaf, value = path[-1], parent[path[-1]]
    if how == "misspell":
        parent[leaf + "x"] = parent.pop(leaf)
        return d
    wrong = {
        "word": lambda: "banana",
        "list": lambda: [1.0, 2.0],
        "mapping": lambda: {"a": 1.0},
        "bool": lambda: True,
        "bool_word": lambda: "yes",
        "negative": lambda: -abs(value) - 1.0,
        "nan": lambda: [math.nan] * max(1, len(value)) if isinstance(value, list) else math.nan,
    }
    parent[leaf] = wrong[how]()
    return d


CASES = [(f, node, path) for f in SCENARIOS for node, path in leaves(yaml.safe_load(f.read_text()))]


def test_the_shipped_scenarios_have_leaves_to_mutate():
    assert len(SCENARIOS) >= 8 and len(CASES) >= 20


@pytest.mark.serial  # each refusal within a second: a wall-clock bound
@settings(derandomize=True, max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_a_mutated_scenario_is_refused_in_one_line(tmp_path_factory, data):
    f, node, path = data.draw(st.sampled_from(CASES))
    how = data.draw(st.sampled_from(mutations(spec_of(node, path))))
    out = tmp_path_factory.mktemp("fuzz") / f"{f.stem}_{how}.yaml"
    out.write_text(yaml.safe_dump(mutate(yaml.safe_load(f.read_text()), node, path, how), sort_keys=False))
    t0 = time.monotonic()
    with pytest.raises(ConfigError) as e:
        load_system_config(str(out))
    msg = str(e.value)
    assert time.monotonic() - t0 < 1.0
    assert "\n" not in msg and str(out) in msg, msg
    if how == "misspell":
        assert "unknown" in msg and "did you mean" in msg


@pytest.mark.parametrize(
    "how,words", [("word", "is not allowed"), ("misspell", "did you mean"), ("bool_word", "must be bool")]
)
def test_run_sh_refuses_a_mutated_scenario_with_exit_2(tmp_path, how, words):
    f = ROOT / "config" / "scenarios" / "mission.yaml"
    data = yaml.safe_load(f.read_text())
    node, path = next((n, p) for n, p in leaves(data) if how in mutations(spec_of(n, p)))
    out = tmp_path / "mutated.yaml"
    out.write_text(yaml.safe_dump(mutate(data, node, path, how), sort_keys=False))
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(50)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    p = subprocess.run(
        [sys.executable, "-m", "usvuav_sim.run.launcher", "--scenario", str(out), "--check"],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=ROOT,
    )
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr, p.stderr
    assert words in p.stderr and str(out) in p.stderr

"""The config schema (odg/schema.py): every value checked before an episode starts.

In-process on the validator (fast): the reported cases give their exact line; a bad number
(0, -1, NaN, a string) put into every numeric leaf of the default config and of each method's gives
either "valid" or exactly one problem naming that leaf, never another exception; every shipped
option is valid; every numeric key of every YAML under conf/ has an explicit rule; unknown keys
name the nearest existing ones. The same cases end to end through run.py are in
tests/test_reliability_errors.py.
"""

from __future__ import annotations

import math
import random
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import odg.config  # noqa: F401  (resolvers)
from odg.schema import (GENERIC, RELATIONS, RULES, ConfigError, check_config, config_keys, nearest_keys,
                        rule_deciding, rule_for, unknown_key_message, validate_config)

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
METHODS = sorted(p.stem for p in (CONF / "method").glob("*.yaml"))
BAD_VALUES = (0, -1, float("nan"), "abc")


def _compose(*overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def _default_groups() -> set[str]:
    """The groups conf/config.yaml's defaults list names (``override hydra/...`` entries aside)."""
    defaults = yaml.safe_load((CONF / "config.yaml").read_text())["defaults"]
    return {k for d in defaults if isinstance(d, dict) for k in d if not k.startswith("override ")}


def _compose_option(group: str, option: str, default_groups: set[str]):
    """A group option composed into the default config (``+group=option`` for a group that is
    not in the defaults list, such as ``sweep``); inside an ``initialize_config_dir`` block."""
    return compose("config", overrides=[f"{group}={option}" if group in default_groups else f"+{group}={option}"])


def _numeric_leaves(tree, prefix=""):
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _numeric_leaves(v, f"{prefix}{k}.")
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _numeric_leaves(v, f"{prefix}{i}.")
    elif isinstance(tree, (int, float)) and not isinstance(tree, bool):
        yield prefix[:-1], tree


def _options():
    return [(g.name, o.stem) for g in sorted(p for p in CONF.iterdir() if p.is_dir())
            for o in sorted(g.glob("*.yaml"))]


# ----------------------------------------------------------------------------- the rule table


def test_rules_parse_and_relations_name_ruled_keys():
    assert RULES[-1][0] == GENERIC and rule_for("no.such.key").pattern == GENERIC
    for a, op, b in RELATIONS:
        for k in (a, b):
            assert rule_for(k).kind in ("int", "float"), (k, rule_for(k))


CASES = {  # the cases (run.py method=odg_full env=randobs <override>)
    "seed=-1": "seed=-1: must be an integer in [0, 2^32)",
    "policy.num_samples=0": "policy.num_samples=0: must be an integer >= 1",
    "robot.max_v=0": "robot.max_v=0: must be > 0 (m/s)",
    "camera.width=0": "camera.width=0: must be an integer >= 1 (px)",
    "guidance.weight=nan": "guidance.weight=nan: must be a finite number >= 0",
}


@pytest.mark.parametrize("override", list(CASES))
def test_reported_cases_in_process(override):
    cfg = _compose("method=odg_full", "env=randobs", override)
    assert [p.line for p in check_config(cfg)] == [CASES[override]]
    with pytest.raises(ConfigError) as ei:
        validate_config(cfg)
    assert str(ei.value) == CASES[override]


def test_several_bad_values_one_line_each():
    cfg = _compose("seed=-1", "robot.max_v=0", "camera.near=20")
    lines = sorted(p.line for p in check_config(cfg))
    assert lines == ["camera.near=20: must be < camera.far (12.0)", "robot.max_v=0: must be > 0 (m/s)",
                     "seed=-1: must be an integer in [0, 2^32)"]
    with pytest.raises(ConfigError) as ei:
        validate_config(cfg)
    assert len(ei.value.lines) == 3 and "(and 2 more)" in str(ei.value) and "\n" not in str(ei.value)


def test_interpolated_copy_is_not_reported_twice():
    cfg = _compose("method=odg_replan", "robot.radius=-1")  # planner/replanner.robot_radius: ${robot.radius}
    assert [p.line for p in check_config(cfg)] == ["robot.radius=-1: must be > 0 (m)"]


def test_missing_and_unresolvable_values():
    cfg = _compose("policy=nomad_official")
    assert [p.line for p in check_config(cfg)] == ["policy.checkpoint=???: must be set to a string"]
    cfg = _compose("planner.robot_radius=${robot.nope}")
    with pytest.raises(ConfigError) as ei:
        validate_config(cfg)
    assert str(ei.value).startswith("planner.robot_radius=") and "cannot be resolved" in str(ei.value)


# ----------------------------------------------------------------------------- property: bad numbers


def _set(cfg, key, value):
    OmegaConf.update(cfg, key, value, merge=False)


@pytest.mark.parametrize("method", [None, *METHODS], ids=["default", *METHODS])
def test_bad_number_in_any_leaf_gives_valid_or_one_problem_naming_it(method):
    cfg = _compose(*([f"method={method}"] if method else []))
    assert check_config(cfg) == []
    raw = OmegaConf.to_container(cfg, resolve=False)
    leaves = [k for k, _ in _numeric_leaves(OmegaConf.to_container(cfg, resolve=True))
              if not k.startswith("env.")]  # env: the layout's own schema (tests/test_layout.py)
    assert len(leaves) > 40
    # every leaf (the validator takes ~5 ms a config: ~2 s per config for all of them), in a
    # seeded shuffled order so that no leaf's check depends on the one before it
    random.Random(f"schema-{method}").shuffle(leaves)
    pristine = OmegaConf.create(raw)  # never changed: each leaf's original value (one copy, not one per leaf)
    for key in leaves:
        original = OmegaConf.select(pristine, key)
        for bad in BAD_VALUES:
            _set(cfg, key, bad)
            try:
                problems = check_config(cfg)
            finally:
                _set(cfg, key, original)
            named = [p for p in problems if key in p.line or key.startswith(p.key + ".")]
            assert problems == [] or (len(problems) == 1 and named), (key, bad, [p.line for p in problems])
            if isinstance(bad, float) and math.isnan(bad) or (isinstance(bad, str) and rule_deciding(key).explicit):
                assert len(problems) == 1, (key, bad, "NaN (or, under an explicit rule, a string) passed")
            for p in problems:
                assert "\n" not in p.line
        assert check_config(cfg) == [], key  # restored


# ----------------------------------------------------------------------------- shipped options


@pytest.mark.slow
def test_every_shipped_option_is_valid():
    bad = {}
    groups = _default_groups()
    assert {"method", "env", "policy", "robot"} <= groups and "sweep" not in groups
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):  # one for all 80-odd composes
        for group, option in _options():
            cfg = _compose_option(group, option, groups)
            if OmegaConf.is_missing(cfg.policy, "checkpoint"):
                cfg.policy.checkpoint = "/dev/null"
            problems = check_config(cfg)
            if problems:
                bad[f"{group}={option}"] = [p.line for p in problems]
    assert not bad, bad


def _yaml_numeric_keys(path: Path) -> list[tuple[str, object]]:
    """(global dotted key, value) of every numeric leaf a group option's YAML sets."""
    text = path.read_text()
    head = "".join(text.splitlines(True)[:3])
    group = path.parent.relative_to(CONF).as_posix().replace("/", ".")
    pkg = "" if "@package _global_" in head or path.parent == CONF else group
    node = yaml.safe_load(text) or {}
    node = {k: v for k, v in node.items() if k not in ("defaults", "hydra")}
    return [(f"{pkg}.{k}" if pkg else k, v) for k, v in _numeric_leaves(node)]


def test_every_numeric_key_in_conf_has_an_explicit_rule():
    uncovered = []
    for f in sorted(CONF.rglob("*.yaml")):
        if f.name == "train.yaml":  # the training entry point's own config, not an episode's
            continue
        for key, value in _yaml_numeric_keys(f):
            if not rule_deciding(key).explicit:
                uncovered.append(f"{f.relative_to(ROOT)}: {key}={value}")
    assert not uncovered, (
        "numeric config keys without a rule (only 'every number finite' applies to them); add a line "
        "(pattern, spec, unit), e.g. ('group.key', 'float > 0', 'm'), to RULES in odg/schema.py for: "
        + "; ".join(uncovered))


# ----------------------------------------------------------------------------- unknown keys


def test_nearest_keys():
    known = config_keys(OmegaConf.to_container(_compose("method=odg_full"), resolve=False))
    assert unknown_key_message("mapper.resolution", known) == (
        "unknown key mapper.resolution; did you mean mapper.overhead.resolution or mapper.bev.resolution?")
    assert nearest_keys("max_v", known) == ["robot.max_v"]
    assert nearest_keys("guidance.wieght", known) == ["guidance.weight"]
    assert nearest_keys("robot.maxv", known)[0] == "robot.max_v"
    assert nearest_keys("camera.witdh", known)[0] == "camera.width"
    assert "no such key" in unknown_key_message("zzz.qqq", known) and "+zzz.qqq=" in unknown_key_message("zzz.qqq", known)


def test_check_override_keys(tmp_path):
    from odg.cli import check_override_keys

    assert check_override_keys(["method=odg_full", "robot.max_v=0", "seed=0"], CONF) == []
    assert check_override_keys(["mapper.resolution=-0.05"], CONF) == [
        "unknown key mapper.resolution; did you mean mapper.overhead.resolution or mapper.bev.resolution?"]
    assert check_override_keys(["+extra.key=1", "~plot"], CONF) == []
    [line] = check_override_keys(["-m", "method=nomad,odg_full", "selector.num_headings=5"], CONF)
    assert line.startswith("unknown key selector.num_headings with selector=none; it exists with ")
    assert "selector=traversability" in line
    # a sweep file's params are checked too
    (tmp_path / "sweep").mkdir()
    (tmp_path / "sweep" / "typo.yaml").write_text(
        "# @package _global_\nhydra:\n  sweeper:\n    params:\n      guidance.wieght: 0.1,0.2\n")
    assert check_override_keys(["-m", f"hydra.searchpath=[file://{tmp_path}]", "+sweep=typo"], CONF) == [
        "unknown key guidance.wieght; did you mean guidance.weight?"]

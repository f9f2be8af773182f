"""The config schema: every value of the composed config checked once, before an episode starts.

``run.py`` calls :func:`validate_config` on the composed config before any world, torch model or
simulator is built; a bad value fails with one line per problem, naming the key, the value and
what is allowed (``error: robot.max_v=0: must be > 0 (m/s)``, exit code 2). ``odg/cli.py`` checks
before Hydra composes that every ``key=value`` on the command line names an existing key, with
the nearest existing keys as a suggestion (:func:`unknown_key_message`).

Why a rule table and not Hydra structured configs: config groups are a registry (one class + one
YAML per option, built with ``_target_``); a dataclass per group in the ConfigStore would have to
list every option's keys in one place and would reject the keys of a new option until its
dataclass changed. Rules keyed by dotted key patterns (``fnmatch``) instead say what a *key*
means wherever it appears, so a new option that reuses existing keys needs nothing here, and a
new key is one line in :data:`RULES`. ``tests/test_schema.py`` fails, naming the key, when a
numeric key of any YAML under ``conf/`` is covered only by the last, generic rule.

How a key is checked
--------------------
The config is resolved (interpolations substituted) and walked; the **first** rule in
:data:`RULES` whose pattern matches the dotted key decides (list items are ``key.0``, ``key.1``;
``*`` matches across dots). A spec is::

    int | float | bool | str          the type (an int is accepted where a float is expected)
    <type> > a   (also >=, <, <=)     one bound
    <type> in [a, b]  ( [a, b) (a, b] (a, b) )   both bounds; 2^32 is accepted as a bound
    ... | null                        null is allowed too
    one of a, b, c                    a string from this list
    float[3]                          a list of 3 numbers (a bound applies to every item)
    float[]                           a list of any length
    layout                            the subtree is left to odg/sim/layout.py (whose one-line
                                      errors name the layout file and the field)
    any                               only the generic rule: every number finite

Every number must be finite (NaN and inf are always refused). A value that is a plain reference
to another key (``planner.robot_radius: ${robot.radius}``) is not reported again when its source
is. :data:`RELATIONS` then checks pairs of keys (``camera.near < camera.far``) whose values each
passed their own rule. All problems are reported, one line each.

Adding a rule: put ``("group.key", "float > 0", "unit")`` into :data:`RULES` above the more
general patterns (the suffix conventions ``*_hz``, ``*_s``, ``*.resolution``... come last) and,
if two keys constrain each other, a line into :data:`RELATIONS`.

This module imports nothing heavy (no numpy, torch or simulator): it runs before they load.
"""

from __future__ import annotations

import difflib
import fnmatch
import functools
import math
import operator
import re
from dataclasses import dataclass
from typing import Any, Iterator

from odg.errors import OdgError

# (dotted key pattern, spec, unit shown in the message). First match wins.
RULES: list[tuple[str, str, str]] = [
    # ---------------------------------------------------------------- top level (conf/config.yaml)
    ("path", "int >= 1", ""),  # 1-based index into env.paths (its upper end: the layout)
    ("seed", "int in [0, 2^32)", ""),
    ("resume", "bool", ""),
    ("plot", "bool", ""),
    ("video", "bool", ""),
    ("sweep_name", "str", ""),
    ("odometry_noise_level", "float >= 0", ""),  # the noise knob k of +sweep=odometry_noise
    # ---------------------------------------------------------------- every group
    ("*._target_", "str", ""),
    ("*._partial_", "bool", ""),
    # ---------------------------------------------------------------- env: the layout's own schema
    ("env", "layout", ""),
    ("env.*", "layout", ""),
    # ---------------------------------------------------------------- method
    ("method.name", "str", ""),
    # ---------------------------------------------------------------- guidance (Eq. 5-6)
    ("guidance.weight", "float >= 0", ""),  # w
    ("guidance.step_size", "float >= 0", ""),  # eta
    ("guidance.guide_steps", "int >= 0", ""),  # the final denoising steps guided
    ("guidance.eps", "float > 0", ""),
    ("guidance.autograd", "bool", ""),
    # ---------------------------------------------------------------- selector (Eq. 7)
    ("selector.num_headings", "int >= 1", ""),
    ("selector.fan_deg", "float in [0, 180]", "deg"),  # half-angle of the fan
    ("selector.horizon", "float > 0", "m"),
    ("selector.near_range", "float > 0", "m"),
    ("selector.rail_offset", "float >= 0", "m"),
    ("selector.unknown_weight_deg", "float >= 0", "deg"),
    ("selector.shorter_ranges", "float[] > 0", "m"),  # graded: near ranges retried, each < near_range
    ("selector.side_switch_deg", "float >= 0", "deg"),  # graded: hysteresis between the sides of d̂
    ("selector.probe", "float > 0", "m"),  # geodesic: where each heading's distance-to-waypoint is read
    ("selector.w_phi_m_per_rad", "float >= 0", "m/rad"),  # geodesic: cost of deviating from d̂
    ("selector.switch_margin_m", "float >= 0", "m"),  # geodesic: hysteresis for last frame's heading
    ("selector.unknown_factor", "float > 0", ""),  # geodesic: crossing cost of an unknown cell (free: 1)
    ("selector.obstacle_factor", "float > 0", ""),  # geodesic: crossing cost of an obstacle cell
    ("selector.inflation_factor", "float >= 0", ""),  # geodesic: Nav2-style inflation of crossing costs
    ("selector.clearance_decay", "float > 0", "1/m"),  # geodesic: decay of the inflation with distance
    # ---------------------------------------------------------------- execution (conf/execution)
    ("execution.sample", "one of first, aligned", ""),
    ("execution.heading", "one of sample, selected", ""),
    ("execution.turn_in_place_deg", "float in (0, 180] | null", "deg"),
    ("execution.yield_m", "float > 0 | null", "m"),  # odg_people: wait while a mover is this near and no heading is admissible
    ("execution.caution_v", "float >= 0 | null", "m/s"),  # odg_people: speed cap beside hidden tall obstacles
    ("execution.caution_m", "float > 0", "m"),
    ("execution.caution_deg", "float in (0, 180]", "deg"),
    ("execution.caution_min_cells", "int >= 1", ""),
    # ---------------------------------------------------------------- memory (conf/memory)
    ("memory.memory_s", "float >= 0", "s"),  # forget a cell not seen for this long
    ("memory.size_m", "float > 0", "m"),  # side of the memory square
    ("memory.margin", "float >= 0", "m"),  # ${mapper.bev.margin}
    ("memory.hidden_s", "float > 0 | null", "s"),  # odg_people: how long one tall sighting counts
    ("memory.tall_renew", "bool", ""),  # a tall cell seen again as an obstacle stays tall
    ("memory.movers.link_m", "float > 0", "m"),  # odg/mapping/mover_tracking.py
    ("memory.movers.min_points", "int >= 1", ""),
    ("memory.movers.gate_m", "float > 0", "m"),
    ("memory.movers.min_hits", "int >= 1", ""),
    ("memory.movers.min_speed", "float >= 0", "m/s"),
    ("memory.movers.min_radius", "float > 0", "m"),
    ("memory.movers.max_radius", "float > 0", "m"),
    ("memory.movers.quiet_s", "float > 0 | null", "s"),  # a dynamic cell held no obstacle this long before
    # ---------------------------------------------------------------- replanner
    ("replanner.stall_s", "float > 0", "s"),
    ("replanner.min_progress_m", "float >= 0", "m"),
    ("replanner.no_heading_s", "float > 0", "s"),
    ("replanner.cooldown_s", "float >= 0", "s"),
    ("replanner.mark_radius_m", "float >= 0", "m"),
    ("replanner.max_range_m", "float > 0 | null", "m"),
    ("replanner.clear_start_m", "float >= 0", "m"),
    ("replanner.robot_radius", "float > 0", "m"),
    ("replanner.bev_margin", "float >= 0", "m"),
    ("replanner.repeat_block_m", "float > 0 | null", "m"),  # close a passage where a stall repeats
    ("replanner.block_len_m", "float > 0", "m"),
    ("replanner.skip_dynamic", "bool", ""),  # do not mark into M what appeared on floor seen before
    ("replanner.skip_tall", "bool", ""),  # do not mark into M where an obstacle was seen tall (a person)
    ("replanner.skip_structure", "bool", ""),  # do not mark into M beside M's own walls and furniture
    ("replanner.blocked_ahead_m", "float > 0 | null", "m"),  # replan when the route ahead crosses a mark
    # ---------------------------------------------------------------- localizer (conf/localizer/map.yaml)
    ("localizer.period", "int >= 1", "cycles"),  # odg/mapping/map_localization.py: cycles between matches
    ("localizer.window_m", "float > 0", "m"),
    ("localizer.step_m", "float > 0", "m"),
    ("localizer.window_deg", "float >= 0", "deg"),
    ("localizer.step_deg", "float > 0", "deg"),
    ("localizer.refine", "bool", ""),
    ("localizer.sigma_m", "float > 0", "m"),
    ("localizer.z_high", "float >= 0", "m"),
    ("localizer.z_max", "float > 0", "m"),
    ("localizer.max_range_m", "float > 0", "m"),
    ("localizer.max_points", "int >= 1", ""),
    ("localizer.min_points", "int >= 1", ""),
    ("localizer.min_score", "float in [0, 1]", ""),
    ("localizer.min_gain", "float >= 0", ""),
    ("localizer.gain", "float in (0, 1]", ""),
    ("localizer.prior", "float >= 0", ""),
    ("localizer.max_dist_m", "float > 0 | null", "m"),
    ("localizer.ambiguity", "float >= 0", ""),
    ("localizer.max_spread_m", "float >= 0", "m"),
    ("localizer.max_spread_deg", "float >= 0", "deg"),
    ("localizer.confirm_m", "float > 0 | null", "m"),
    # ---------------------------------------------------------------- local planner (conf/local_planner)
    ("local_planner.max_v", "float > 0", "m/s"),  # ${robot.max_v}
    ("local_planner.max_w", "float > 0", "rad/s"),  # ${robot.max_w}
    ("local_planner.v_min", "float <= 0", "m/s"),
    ("local_planner.horizon", "int >= 1", "steps"),
    ("local_planner.num_samples", "int >= 2", ""),
    ("local_planner.iterations", "int >= 1", ""),
    ("local_planner.temperature", "float > 0", ""),
    ("local_planner.gamma", "float >= 0", ""),
    ("local_planner.primitives_v", "float[] in [0, 1]", ""),  # fractions of max_v
    ("local_planner.primitives_w", "int >= 0", ""),
    ("local_planner.primitives_turn_steps", "float[] >= 1", "steps"),
    ("local_planner.noise_v", "float > 0", "m/s"),
    ("local_planner.noise_w", "float > 0", "rad/s"),
    ("local_planner.w_*", "float >= 0", ""),  # cost weights
    ("local_planner.heading_radius", "float >= 0", "m"),
    ("local_planner.clearance_decay", "float >= 0", "1/m"),
    ("local_planner.unknown_factor", "float > 0", ""),
    ("local_planner.obstacle_factor", "float > 0", ""),
    ("local_planner.inflation_factor", "float >= 0", ""),
    ("local_planner.log_rollouts", "int >= 0", ""),
    ("local_planner.threads", "int >= 1 | null", ""),
    # ---------------------------------------------------------------- policy
    ("policy.name", "str", ""),
    ("policy.checkpoint", "str", ""),  # path to the .pth file
    ("policy.num_samples", "int >= 1", ""),
    ("policy.num_diffusion_iters", "int >= 1", ""),
    ("policy.threads", "int >= 1 | null", ""),  # torch threads (null: torch's default)
    ("policy.engine", "one of fast, exact, eager, onnx, openvino", ""),
    # ---------------------------------------------------------------- robot
    ("robot.radius", "float > 0", "m"),
    ("robot.height", "float > 0", "m"),
    ("robot.mass", "float > 0", "kg"),
    ("robot.max_v", "float > 0", "m/s"),
    ("robot.max_w", "float > 0", "rad/s"),
    ("robot.footprint", "float[2] > 0 | null", "m"),  # box body (length, width); null: the radius cylinder
    # ---------------------------------------------------------------- onboard camera
    ("camera.width", "int >= 1", "px"),
    ("camera.height", "int >= 1", "px"),
    ("camera.hfov_deg", "float in (0, 180)", "deg"),
    ("camera.mount_xyz", "float[3]", "m"),  # in the body frame
    ("camera.pitch_deg", "float in [-90, 90]", "deg"),  # > 0: down
    ("camera.near", "float > 0", "m"),
    ("camera.far", "float > 0", "m"),
    # ---------------------------------------------------------------- sensors (odg/sensors; none: ideal)
    ("sensors.scale", "float >= 0", ""),
    *[(f"sensors.{camera}.{key}", rule, unit) for camera in ("onboard", "overhead") for key, rule, unit in (
        ("baseline_m", "float > 0", "m"),
        ("disparity_std_px", "float >= 0", "px"),
        ("range_std_m", "float >= 0", "m"),
        ("min_range_m", "float >= 0", "m"),
        ("max_range_m", "float > 0 | null", "m"),
        ("edge_dropout", "float in [0, 1]", ""),
        ("edge_rel_jump", "float > 0", ""),
        ("lowtex_dropout", "float in [0, 1]", ""),
        ("patch_px", "int >= 1", "px"),
        ("speckle", "float in [0, 1]", ""),
        ("median_px", "int in [0, 5]", "px"),  # 0, 3 or 5 (odg/sensors/depth_noise.py)
    )],  # the two depth cameras share one model (odg/sensors/depth_noise.py)
    ("sensors.calibration.translation_std_m", "float >= 0", "m"),
    ("sensors.calibration.rotation_std_deg", "float >= 0", "deg"),
    ("sensors.actuation.latency_periods", "float in [0, 1]", ""),
    ("sensors.actuation.speed_error_std", "float >= 0", ""),
    ("sensors.actuation.turn_error_std", "float >= 0", ""),
    # ---------------------------------------------------------------- mapper (height bands, m)
    ("mapper.overhead.h_lo", "float", "m"),
    ("mapper.overhead.h_hi", "float", "m"),
    ("mapper.overhead.h_ceil", "float > 0", "m"),
    ("mapper.bev.tau_f", "float > 0", "m"),
    ("mapper.bev.z_min", "float", "m"),
    ("mapper.bev.z_max", "float > 0", "m"),
    ("mapper.bev.margin", "float >= 0", "m"),
    ("mapper.bev.tall_m", "float > 0 | null", "m"),  # odg_people: a point this high marks a cell tall (a standing person)
    ("mapper.bev.clip_rows", "int >= 0", ""),  # top image rows whose obstacle points mark a cell cut off (odg/mapping/bev.py)
    ("mapper.bev.extent", "float[] > 0", "m"),  # (forward, half width, back) of the BEV window
    # ---------------------------------------------------------------- planner, segmenter
    ("planner.robot_radius", "float > 0", "m"),
    ("planner.inflation_radius", "float >= 0", "m"),
    ("planner.cost_scaling", "float > 0", ""),
    ("planner.inflation_weight", "float >= 0", ""),
    ("planner.unknown_is_lethal", "bool", ""),
    ("segmenter.epsilon", "float > 0", "m"),
    # ---------------------------------------------------------------- episode rules
    ("episode.rate_hz", "float > 0", "Hz"),
    ("episode.physics_hz", "float > 0", "Hz"),
    ("episode.stop_radius", "float >= 0", "m"),
    ("episode.success_radius", "float > 0", "m"),
    ("episode.time_budget_s", "float > 0 | null", "s"),  # null: budget_factor * l / max_v + offset
    ("episode.budget_factor", "float > 0", ""),
    ("episode.budget_offset_s", "float >= 0", "s"),
    ("episode.waypoint_index", "int in [0, 7]", ""),  # NoMaD predicts 8 waypoints
    ("episode.odometry_noise.*", "float >= 0", ""),  # standard deviations
    ("episode.end_on_collision", "bool", ""),  # episode=barn: the first contact onset ends the run
    # ---------------------------------------------------------------- logger
    ("logger.wandb", "bool", ""),
    ("logger.rerun", "bool", ""),
    ("logger.project", "str", ""),
    ("logger.mode", "str", ""),
    # ---------------------------------------------------------------- conventions (any group)
    ("*.resolution", "float > 0", "m"),
    ("*_hz", "float > 0", "Hz"),
    ("*.num_*", "int >= 1", ""),
    ("*.seed", "int >= 0", ""),
    ("*_s", "float >= 0", "s"),
    # ---------------------------------------------------------------- the generic last rule
    ("*", "any", ""),
]

# (key a, operator, key b): checked when both exist and each passed its own rule.
RELATIONS: list[tuple[str, str, str]] = [
    ("camera.near", "<", "camera.far"),
    ("mapper.overhead.h_lo", "<", "mapper.overhead.h_hi"),
    ("mapper.overhead.h_hi", "<", "mapper.overhead.h_ceil"),
    ("mapper.bev.z_min", "<", "mapper.bev.z_max"),
    ("selector.near_range", "<=", "selector.horizon"),
    ("guidance.guide_steps", "<=", "policy.num_diffusion_iters"),
    ("episode.rate_hz", "<=", "episode.physics_hz"),
]

_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}
GENERIC = "*"


# ------------------------------------------------------------------------------------- rules


@dataclass(frozen=True)
class Rule:
    pattern: str
    kind: str  # int | float | bool | str | choice | vec | layout | any
    lo: float | None = None
    lo_open: bool = False
    hi: float | None = None
    hi_open: bool = False
    nullable: bool = False
    choices: tuple[str, ...] = ()
    length: int | None = None  # vec: None for a list of any length
    unit: str = ""
    bounds_text: str = ""  # the bounds as written in the spec ("> 0", "in [0, 2^32)")

    @property
    def explicit(self) -> bool:
        """False only for the generic last rule."""
        return self.pattern != GENERIC

    @property
    def node_rule(self) -> bool:
        """Applies to a whole subtree (a list, a layout) rather than to one scalar leaf."""
        return self.kind in ("vec", "layout")

    def expected(self, finite: bool = False) -> str:
        """What is allowed, as the message says it: ``> 0 (m/s)``, ``an integer >= 1``."""
        b = f" {self.bounds_text}" if self.bounds_text else ""
        if self.kind == "int":
            s = f"an integer{b}"
        elif self.kind == "float":
            s = (f"a finite number{b}" if finite or not b else f"a number{b}")
        elif self.kind == "vec":
            s = f"a list of {'' if self.length is None else f'{self.length} '}finite numbers{b}"
        elif self.kind == "bool":
            s = "true or false"
        elif self.kind == "str":
            s = "a string"
        elif self.kind == "choice":
            s = "one of " + ", ".join(self.choices)
        else:
            s = "a finite number"
        if self.nullable:
            s += " or null"
        return s + (f" ({self.unit})" if self.unit else "")

    def bounds_ok(self, x: float) -> bool:
        if self.lo is not None and not (x > self.lo if self.lo_open else x >= self.lo):
            return False
        if self.hi is not None and not (x < self.hi if self.hi_open else x <= self.hi):
            return False
        return True


def _num(tok: str) -> float:
    tok = tok.strip()
    m = re.fullmatch(r"(-?\d+)\^(\d+)", tok)
    if m:
        return float(int(m.group(1)) ** int(m.group(2)))
    return float(tok)


_BOUND = re.compile(r"^(>=|<=|>|<)\s*(\S+)$")
_RANGE = re.compile(r"^in\s*([\[(])\s*([^,]+),\s*([^\])]+)([\])])$")


def parse_rule(pattern: str, spec: str, unit: str = "") -> Rule:
    """A :class:`Rule` from a spec string of :data:`RULES` (grammar in the module docstring)."""
    s = spec.strip()
    nullable = False
    if s.endswith("| null"):
        nullable, s = True, s[: -len("| null")].strip()
    if s.startswith("one of "):
        return Rule(pattern, "choice", choices=tuple(c.strip() for c in s[len("one of "):].split(",")),
                    nullable=nullable, unit=unit)
    if s in ("bool", "str", "layout", "any"):
        return Rule(pattern, s, nullable=nullable, unit=unit)
    m = re.match(r"^(int|float)(?:\[(\d*)\])?\s*(.*)$", s)
    if not m:
        raise ValueError(f"odg/schema.py: rule {pattern!r}: cannot parse spec {spec!r}")
    kind, length, rest = m.group(1), m.group(2), m.group(3).strip()
    kw: dict[str, Any] = {}
    if rest:
        b = _BOUND.match(rest)
        r = _RANGE.match(rest)
        if b:
            op, v = b.group(1), _num(b.group(2))
            if op.startswith(">"):
                kw.update(lo=v, lo_open=op == ">")
            else:
                kw.update(hi=v, hi_open=op == "<")
        elif r:
            kw.update(lo=_num(r.group(2)), lo_open=r.group(1) == "(", hi=_num(r.group(3)), hi_open=r.group(4) == ")")
        else:
            raise ValueError(f"odg/schema.py: rule {pattern!r}: cannot parse bounds {rest!r}")
    if length is not None:
        return Rule(pattern, "vec", length=int(length) if length else None, nullable=nullable, unit=unit,
                    bounds_text=rest, **kw)
    return Rule(pattern, kind, nullable=nullable, unit=unit, bounds_text=rest, **kw)


_RULES: list[Rule] = [parse_rule(*r) for r in RULES]


@functools.lru_cache(maxsize=4096)  # the rules are fixed at import; a check looks up ~150 keys against ~100 patterns
def rule_for(key: str) -> Rule:
    """The first rule whose pattern matches the dotted ``key`` (the generic one at worst)."""
    for r in _RULES:
        if fnmatch.fnmatchcase(key, r.pattern):
            return r
    return _RULES[-1]


def rule_deciding(key: str) -> Rule:
    """The rule that decides the leaf ``key`` when a config is checked: a node rule of an
    ancestor (``camera.mount_xyz`` for ``camera.mount_xyz.0``, ``env`` for ``env.room.size.0``)
    or else the leaf's own."""
    parts = key.split(".")
    for i in range(1, len(parts)):
        r = rule_for(".".join(parts[:i]))
        if r.node_rule:
            return r
    return rule_for(key)


# ------------------------------------------------------------------------------------- checks


@dataclass(frozen=True)
class Problem:
    key: str
    value: Any
    reason: str

    @property
    def line(self) -> str:
        return f"{self.key}={fmt_value(self.value)}: {self.reason}"


class ConfigError(OdgError):
    """One or more config values out of their allowed range (one :class:`Problem` each)."""

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        n = len(self.problems)
        super().__init__(self.problems[0].line + (f" (and {n - 1} more)" if n > 1 else ""))

    @property
    def lines(self) -> list[str]:
        return [p.line for p in self.problems]


def fmt_value(v: Any) -> str:
    """A value as the user would type it: ``0``, ``-0.05``, ``nan``, ``'fast'``, ``null``."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v)))
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {fmt_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, str):
        return v if v == "???" else repr(v)
    return str(v)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_value(rule: Rule, value: Any) -> str | None:
    """Why ``value`` breaks ``rule`` (the text after ``must be``), or None if it is allowed."""
    if value is None:
        return None if rule.nullable or rule.kind == "any" else f"must be {rule.expected()}"
    k = rule.kind
    if k == "any":
        if _is_number(value) and not math.isfinite(value):
            return "must be a finite number"
        return None
    if k == "bool":
        return None if isinstance(value, bool) else f"must be {rule.expected()}"
    if k == "str":
        return None if isinstance(value, str) else f"must be {rule.expected()}"
    if k == "choice":
        return None if isinstance(value, str) and value in rule.choices else f"must be {rule.expected()}"
    if k == "int":
        ok = isinstance(value, int) and not isinstance(value, bool) and rule.bounds_ok(value)
        return None if ok else f"must be {rule.expected()}"
    if k == "float":
        if not _is_number(value):
            return f"must be {rule.expected()}"
        if not math.isfinite(value):
            return f"must be {rule.expected(finite=True)}"
        if not rule.bounds_ok(value):
            return f"must be {rule.bounds_text}" + (" or null" if rule.nullable else "") + (
                f" ({rule.unit})" if rule.unit else "")
        return None
    if k == "vec":
        ok = (isinstance(value, (list, tuple)) and (rule.length is None or len(value) == rule.length)
              and all(_is_number(x) and math.isfinite(x) and rule.bounds_ok(x) for x in value))
        return None if ok else f"must be {rule.expected()}"
    return None  # layout: checked elsewhere


_REF = re.compile(r"^\$\{(\.*)([A-Za-z_][\w.]*)\}$")


def _ref_target(key: str, raw: Any) -> str | None:
    """The absolute key a plain reference ``${a.b}`` / ``${..b}`` at ``key`` points at."""
    if not isinstance(raw, str):
        return None
    m = _REF.match(raw)
    if not m:
        return None
    dots, rest = len(m.group(1)), m.group(2)
    if dots == 0:
        return rest
    parent = key.split(".")[:-1]
    up = dots - 1
    if up > len(parent):
        return None
    base = parent[: len(parent) - up]
    return ".".join([*base, rest])


def _walk(raw: Any, val: Any, key: str) -> Iterator[tuple[str, Any, Any, Rule]]:
    """(key, raw value, resolved value, rule) of every checked node, depth first."""
    rule = rule_for(key) if key else None
    if rule is not None and (rule.node_rule or not isinstance(val, (dict, list))):
        yield key, raw, val, rule
        return
    if rule is not None and rule.kind not in ("any",) and "*" not in rule.pattern:
        yield key, raw, val, rule  # a mapping/list where the rule wants a scalar
        return
    if isinstance(val, dict):
        for k, v in val.items():
            yield from _walk(raw.get(k) if isinstance(raw, dict) else None, v, f"{key}.{k}" if key else str(k))
    elif isinstance(val, list):
        for i, v in enumerate(val):
            r = raw[i] if isinstance(raw, list) and i < len(raw) else None
            yield from _walk(r, v, f"{key}.{i}")


def _containers(cfg: Any) -> tuple[dict, dict]:
    """(raw, resolved) plain containers of ``cfg`` (a DictConfig or a mapping)."""
    from omegaconf import DictConfig, OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    if not isinstance(cfg, DictConfig):
        cfg = OmegaConf.create(cfg)
    raw = OmegaConf.to_container(cfg, resolve=False)
    try:
        val = OmegaConf.to_container(cfg, resolve=True)
    except OmegaConfBaseException as e:
        key = getattr(e, "full_key", None) or "config"
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise ConfigError([Problem(str(key), OmegaConf.select(cfg, str(key), throw_on_resolution_failure=False),
                                   f"cannot be resolved: {msg}")]) from None
    raw.pop("hydra", None)
    val.pop("hydra", None)
    return raw, val


def select_key(tree: Any, key: str) -> tuple[bool, Any]:
    """(found, value) of dotted ``key`` in a nested dict/list ``tree``."""
    node = tree
    for part in key.split("."):
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            return False, None
    return True, node


def check_config(cfg: Any) -> list[Problem]:
    """Every problem of the composed config ``cfg`` (empty: valid). See the module docstring."""
    raw, val = _containers(cfg)
    problems: dict[str, Problem] = {}
    refs: dict[str, str] = {}
    for key, r, v, rule in _walk(raw, val, ""):
        if r == "???" or v == "???":
            problems[key] = Problem(key, "???", f"must be set to {rule.expected()}")
            continue
        why = check_value(rule, v)
        if why is not None:
            problems[key] = Problem(key, v, why)
            target = _ref_target(key, r)
            if target is not None:
                refs[key] = target
    for key, target in refs.items():  # a copy of a bad value: its source is reported instead
        if target in problems and key in problems:
            del problems[key]
        elif key in problems:
            p = problems[key]
            problems[key] = Problem(key, p.value, f"{p.reason} (from ${{{target}}})")
    for a, op, b in RELATIONS:
        ha, va = select_key(val, a)
        hb, vb = select_key(val, b)
        if not (ha and hb) or a in problems or b in problems or not (_is_number(va) and _is_number(vb)):
            continue
        if not _OPS[op](va, vb):
            problems[a] = Problem(a, va, f"must be {op} {b} ({fmt_value(vb)})")
    return list(problems.values())


def validate_config(cfg: Any) -> None:
    """Raise :class:`ConfigError` (an :class:`OdgError`, one line per problem) unless ``cfg`` is
    valid. Called by ``run.py`` on the composed config before anything is built."""
    problems = check_config(cfg)
    if problems:
        raise ConfigError(problems)


# ------------------------------------------------------------------------------------- unknown keys


def config_keys(tree: Any, prefix: str = "") -> list[str]:
    """Every dotted key of a plain config tree (mappings and their leaves; no list items), in
    config order; the ``hydra`` node is left out."""
    out: list[str] = []
    if isinstance(tree, dict):
        for k, v in tree.items():
            if not prefix and k == "hydra":
                continue
            key = f"{prefix}{k}"
            out.append(key)
            out.extend(config_keys(v, key + "."))
    return out


def nearest_keys(key: str, known: list[str], n: int = 3) -> list[str]:
    """The existing keys a mistyped ``key`` most likely meant: those with the same last component
    under the same group if any (``mapper.resolution`` -> ``mapper.overhead.resolution``,
    ``mapper.bev.resolution``); else the same last component anywhere (``max_v`` ->
    ``robot.max_v``), then the closest keys by difflib's ratio, of the whole key or (same group)
    of the last component, within 0.1 of the best one."""
    head, last = key.split(".", 1)[0], key.rsplit(".", 1)[-1]
    cands = [k for k in known if k != key and not key.startswith(k + ".")
             and not k.rsplit(".", 1)[-1].startswith("_")]
    same_last = [k for k in cands if k.rsplit(".", 1)[-1] == last]
    in_group = [k for k in same_last if k.split(".", 1)[0] == head]
    if in_group:
        return in_group[:n]

    def score(k: str) -> float:
        whole = difflib.SequenceMatcher(None, key, k).ratio()
        if k.split(".", 1)[0] != head or "." not in key:
            return whole
        return max(whole, difflib.SequenceMatcher(None, last, k.rsplit(".", 1)[-1]).ratio())

    scored = sorted(((score(k), i, k) for i, k in enumerate(cands)), key=lambda t: (-t[0], t[1]))
    close = [k for r, _, k in scored if scored and r >= max(0.6, scored[0][0] - 0.1)]
    return list(dict.fromkeys(same_last + close))[:n]


def _join_or(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def unknown_key_message(key: str, known: list[str]) -> str:
    """``unknown key mapper.resolution; did you mean mapper.overhead.resolution or mapper.bev.resolution?``"""
    near = nearest_keys(key, known)
    if near:
        return f"unknown key {key}; did you mean {_join_or(near)}?"
    return f"unknown key {key}: no such key in the config (to add a new key use +{key}=<value>)"

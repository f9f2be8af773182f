"""One method under config variants, side by side: what a setting changed (choose on val).

Records are grouped by method, env family (``procgen_val_3``: ``procgen_val``), the values of config keys (dotted paths into a record's ``config``, e.g.
``localizer.max_dist_m``; a group absent from the config reads ``none``) and by the sensors that
erred (the robustness sweep's factor and level; ``ideal`` without). Each row gives SR and CR with
percentile-bootstrap 95 % CIs over layouts (:func:`odg.analysis.stats.cluster_bootstrap`; over
the (layout, path) scenes for a family of one layout, as randobs), SPL,
the pose error at the end (the odometry's distance from the true pose, median and largest), the
runs touching a person (where any group had one crossing its route), and,
against the row of the reference variant under the same sensors, the successes lost and gained
over the same episodes (method, env, path, seed) and McNemar's exact p.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from odg.analysis.pvalues import mcnemar_exact
from odg.analysis.stats import cluster_bootstrap, env_family

NONE = "none"


def config_value(record: dict, key: str):
    """The value at dotted ``key`` of a record's config; :data:`NONE` where a group is unset."""
    node = record.get("config") or {}
    for part in key.split("."):
        if not isinstance(node, dict) or not node:
            return NONE
        node = node.get(part, NONE)
    return NONE if node is None or node == {} else node


def sensors_setting(record: dict) -> str:
    """``ideal``, ``realistic`` (every factor) or the one factor that erred, with its scale
    (:func:`odg.analysis.robustness_sweep.factor_and_level`)."""
    from odg.analysis.robustness_sweep import factor_and_level

    name, scale = factor_and_level(record)
    return name if name == "ideal" or scale == 1.0 else f"{name} x{scale:g}"


def end_pose_error(record: dict) -> float:
    """Distance (m) between the odometry's last pose and the true one."""
    t, o = np.asarray(record["trajectory"]), np.asarray(record.get("odometry") or record["trajectory"])
    return float(np.hypot(*(t[-1, :2] - o[-1, :2])))


def variant_rows(records: list[dict], keys: list[str], reference: tuple | None = None) -> list[dict]:
    """One row per (method, env family, sensors setting, variant): see the module docstring. ``reference``:
    the variant (a tuple of ``keys``' values, as strings) each row is tested against (default:
    every key at :data:`NONE`)."""
    ref = tuple(reference) if reference is not None else (NONE,) * len(keys)
    groups = defaultdict(list)
    for r in records:
        groups[(r["method"], env_family(r["env"]), sensors_setting(r), tuple(str(config_value(r, k)) for k in keys))].append(r)
    rows = []
    for (method, fam, sens, variant), rs in sorted(groups.items()):
        base = {(x["env"], x["path"], x["seed"]): x for x in groups.get((method, fam, sens, ref), [])}
        pairs = [(base[k]["success"], r["success"]) for r in rs if (k := (r["env"], r["path"], r["seed"])) in base]
        # CIs over layouts; a family of one layout (randobs) over its (layout, path) scenes
        envs = [r["env"] if r["env"] != fam else f"{r['env']}:p{r['path']}" for r in rs]
        err = [end_pose_error(r) for r in rs]
        test = mcnemar_exact([float(a) - float(b) for a, b in pairs]) if pairs and variant != ref else None
        rows.append(dict(method=method, env=fam, sensors=sens, variant=dict(zip(keys, variant)), n=len(rs),
                         sr=cluster_bootstrap([float(r["success"]) for r in rs], envs),
                         cr=cluster_bootstrap([float(r["collided"]) for r in rs], envs),
                         spl=float(np.mean([r["spl"] for r in rs])), err_median=float(np.median(err)), err_max=max(err),
                         people=any(r.get("moving_obstacles") for r in rs),
                         touching=sum((r.get("moving_collisions") or 0) > 0 for r in rs),
                         lost=sum(a and not b for a, b in pairs), gained=sum(b and not a for a, b in pairs),
                         pairs=len(pairs), p=None if test is None else test.p_value))
    return rows


def _short(value: str) -> str:
    """A ``_target_`` value by its class name (``odg.mapping.map_localization.MapLocalizer``: ``MapLocalizer``)."""
    return value.rsplit(".", 1)[-1] if value.count(".") > 1 and value.replace(".", "").replace("_", "").isalnum() else value


def variant_markdown(rows: list[dict]) -> str:
    """The rows as a Markdown table."""
    def ci(e) -> str:
        return f"{e.mean:.2f} [{e.lo:.2f}, {e.hi:.2f}]" if np.isfinite(e.lo) else f"{e.mean:.2f}"

    keys = list(rows[0]["variant"]) if rows else []
    people = any(r.get("people") for r in rows)
    head = ["method", "env", "sensors", *keys, "n", "SR [95 % CI]", "CR [95 % CI]",
            *(["runs touching a person"] if people else []), "SPL", "pose error at the end, median / max [m]",
            "vs reference: lost / gained (pairs)", "McNemar p"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        vs = "reference" if r["p"] is None and not r["lost"] and not r["gained"] and r["pairs"] == r["n"] else \
            f"{r['lost']} / {r['gained']} ({r['pairs']})"
        lines.append("| " + " | ".join([r["method"], r["env"], r["sensors"], *(_short(r["variant"][k]) for k in keys), str(r["n"]),
                                        ci(r["sr"]), ci(r["cr"]),
                                        *([str(r["touching"]) if r.get("people") else "–"] if people else []),
                                        f"{r['spl']:.3f}",
                                        f"{r['err_median']:.2f} / {r['err_max']:.2f}", vs,
                                        "" if r["p"] is None else f"{r['p']:.3f}"]) + " |")
    return "\n".join(lines) + "\n"

"""Config layer: OmegaConf resolvers, paths, and the hash that identifies an episode's result.

Building the parts from a composed config is :mod:`odg.factory` (it sits above everything it
builds; this module imports nothing of the package but its errors, so any stage may use it).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

ASSETS = Path(__file__).resolve().parent / "assets"
REPO_ROOT = Path(__file__).resolve().parents[1]
CONF_DIR = REPO_ROOT / "conf"


def safe_dirname(name: str, limit: int = 180) -> str:
    """A sweep job's override string as one directory name: path separators replaced, long
    names shortened with a hash suffix (still collision-free)."""
    out = str(name).replace("/", "_").replace("\\", "_") or "default"
    if len(out) > limit:
        out = out[: limit - 17] + "_" + hashlib.sha256(out.encode()).hexdigest()[:16]
    return out


def register_resolvers() -> None:
    if not OmegaConf.has_resolver("odg_asset"):
        OmegaConf.register_new_resolver("odg_asset", lambda name: str(ASSETS / name))
    if not OmegaConf.has_resolver("odg_dirname"):
        OmegaConf.register_new_resolver("odg_dirname", safe_dirname)


register_resolvers()


def policy_checkpoint(name: str = "nomad_sim") -> Path:
    """The checkpoint ``conf/policy/<name>.yaml`` names (default: the shipped ``policy=nomad_sim``),
    so the runners' and benchmarks' defaults follow the config rather than a file name of their own."""
    cfg = OmegaConf.load(CONF_DIR / "policy" / f"{name}.yaml")  # every option names its own checkpoint
    return Path(OmegaConf.to_container(cfg, resolve=True)["checkpoint"])

# keys that do not change an episode's result (excluded from its hash)
NON_RESULT_KEYS = ("hydra", "logger", "resume", "plot", "video", "sweep_name")
# groups added after records existed, whose default option changes nothing: left out of the hash
# when at that option, so adding the group does not invalidate finished episodes
_NEUTRAL_DEFAULTS = {"replanner": "odg.planning.replan.NoReplanner"}
_NEUTRAL_EMPTY = ("memory", "local_planner")  # groups whose default option is empty (nothing added)


def config_hash(cfg: DictConfig) -> str:
    """Stable hash of everything that determines an episode's result."""
    node = OmegaConf.to_container(cfg, resolve=True)
    for k in NON_RESULT_KEYS:
        node.pop(k, None)
    for k, target in _NEUTRAL_DEFAULTS.items():
        if k in node and (node[k] is None or (isinstance(node[k], dict) and node[k].get("_target_") == target
                                              and len(node[k]) == 1)):
            node.pop(k)
    for k in _NEUTRAL_EMPTY:
        if k in node and not node[k]:
            node.pop(k)
    blob = json.dumps(node, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]

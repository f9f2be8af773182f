"""Config layer: OmegaConf resolvers, paths, and the hash that identifies an episode's result.

Building the parts from a composed config is :mod:`odg.factory` (it sits above everything it
builds; this module imports nothing of the package but its errors, so any stage may use it).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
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


def checkpoint_dir() -> Path:
    """Where checkpoints that the package does not ship live: ``$ODG_CHECKPOINTS``, else
    ``checkpoints/`` in the checkout (``make train`` writes there; ``runners/fetch_checkpoint.py``
    restores the candidates of the training history there)."""
    env = os.environ.get("ODG_CHECKPOINTS")
    return Path(env).expanduser() if env else REPO_ROOT / "checkpoints"


def register_resolvers() -> None:
    if not OmegaConf.has_resolver("odg_asset"):
        OmegaConf.register_new_resolver("odg_asset", lambda name: str(ASSETS / name))
    if not OmegaConf.has_resolver("odg_checkpoint"):
        OmegaConf.register_new_resolver("odg_checkpoint", lambda name: str(checkpoint_dir() / name))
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
_NEUTRAL_DEFAULTS = {"replanner": "odg.planning.replan.NoReplanner", "sensors": "odg.sensors.Sensors"}
_NEUTRAL_EMPTY = ("memory", "local_planner", "localizer")  # groups whose default option is empty (nothing added)


@functools.lru_cache(maxsize=16)
def _file_digest(path: str, mtime_ns: int, size: int) -> str:
    """sha256 of a file's bytes (cached per path, mtime and size: a 19 MB checkpoint takes ~40 ms)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def weights_digest(path: str | Path) -> str | None:
    """``sha256:<hex>`` of a checkpoint file, or None where it is not a readable file."""
    p = Path(str(path)).expanduser()
    try:
        st = p.stat()
        if not p.is_file():
            return None
        return "sha256:" + _file_digest(str(p.resolve()), st.st_mtime_ns, st.st_size)
    except OSError:
        return None


def _result_node(cfg: DictConfig) -> dict:
    return drop_neutral(OmegaConf.to_container(cfg, resolve=True))


def drop_neutral(node: dict) -> dict:
    """A resolved config ``node`` without :data:`NON_RESULT_KEYS` and without the groups added
    after records existed while they sit at their neutral default (in place; returned)."""
    for k in NON_RESULT_KEYS:
        node.pop(k, None)
    for k, target in _NEUTRAL_DEFAULTS.items():
        if k in node and (node[k] is None or (isinstance(node[k], dict) and node[k].get("_target_") == target
                                              and len(node[k]) == 1)):
            node.pop(k)
    for k in _NEUTRAL_EMPTY:
        if k in node and not node[k]:
            node.pop(k)
    return node


def _digest_of(node: dict) -> str:
    blob = json.dumps(node, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def config_hash(cfg: DictConfig) -> str:
    """Stable hash of everything that determines an episode's result. The checkpoint enters by
    the digest of its weights, not its path: the same sweep in another clone is the same, and
    other weights at one path are not."""
    node = _result_node(cfg)
    pol = node.get("policy")
    if isinstance(pol, dict) and isinstance(pol.get("checkpoint"), str):
        digest = weights_digest(pol["checkpoint"])
        if digest is not None:  # a missing file keeps its path: the episode fails to load it anyway
            pol["checkpoint"] = digest
    return _digest_of(node)


def legacy_config_hash(cfg: DictConfig) -> str:
    """The hash records carried before :func:`config_hash` named checkpoints by digest (the
    checkpoint's absolute path in it): a finished episode of such a sweep, in the same clone,
    still counts as done on resume."""
    return _digest_of(_result_node(cfg))


def result_hashes(cfg: DictConfig) -> tuple[str, str]:
    """(current, legacy) hashes: a record carrying either is this config's."""
    return config_hash(cfg), legacy_config_hash(cfg)

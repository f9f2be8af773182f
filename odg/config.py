"""Config layer: OmegaConf resolvers and building the episode's parts from a composed config.

Config groups are the registry: every option names its class or function with ``_target_``
and :func:`hydra.utils.instantiate` builds it, so a new guidance variant, selector or
environment is one class (or none) plus one YAML file.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from omegaconf import DictConfig, OmegaConf

from odg.errors import OdgError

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

# keys that do not change an episode's result (excluded from its hash)
_NON_RESULT_KEYS = ("hydra", "logger", "resume", "plot", "sweep_name")
# groups added after records existed, whose default option changes nothing: left out of the hash
# when at that option, so adding the group does not invalidate finished episodes
_NEUTRAL_DEFAULTS = {"replanner": "odg.planning.replan.NoReplanner"}


def config_hash(cfg: DictConfig) -> str:
    """Stable hash of everything that determines an episode's result."""
    node = OmegaConf.to_container(cfg, resolve=True)
    for k in _NON_RESULT_KEYS:
        node.pop(k, None)
    for k, target in _NEUTRAL_DEFAULTS.items():
        if k in node and (node[k] is None or (isinstance(node[k], dict) and node[k].get("_target_") == target
                                              and len(node[k]) == 1)):
            node.pop(k)
    blob = json.dumps(node, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


@dataclass
class Parts:
    layout: Any
    guidance: Any
    selector: Any
    planner: Callable
    segmenter: Callable
    mapper: Callable
    bev: Callable
    robot: Any
    camera: Any
    settings: Any
    replanner: Any = None  # None: plan once (the paper)


def instantiate_part(node: DictConfig, group: str) -> Any:
    """``hydra.utils.instantiate`` with a one-line :class:`OdgError` naming the group."""
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    try:
        return instantiate(node)
    except InstantiationException as e:
        cause = e.__cause__ or e
        raise OdgError(f"{group}: cannot build {node.get('_target_', '?')}: {str(cause).splitlines()[0]}") from None


def build_parts(cfg: DictConfig) -> Parts:
    """Instantiate every part of an episode from a composed config."""
    from odg.eval.episode import EpisodeSettings
    from odg.sim.layout import layout_from_cfg
    from odg.sim.odometry import OdometryNoise

    layout = layout_from_cfg(cfg.env)
    ep = OmegaConf.to_container(cfg.episode, resolve=True)
    noise = OdometryNoise(**(ep.pop("odometry_noise", None) or {}))
    try:
        settings = EpisodeSettings(odometry_noise=noise, **ep)
    except TypeError as e:
        raise OdgError(f"episode: {e}") from None
    return Parts(
        layout=layout,
        guidance=instantiate_part(cfg.guidance, "guidance"),
        selector=instantiate_part(cfg.selector, "selector"),
        planner=instantiate_part(cfg.planner, "planner"),
        segmenter=instantiate_part(cfg.segmenter, "segmenter"),
        mapper=instantiate_part(cfg.mapper.overhead, "mapper.overhead"),
        bev=instantiate_part(cfg.mapper.bev, "mapper.bev"),
        robot=instantiate_part(cfg.robot, "robot"),
        camera=instantiate_part(cfg.camera, "camera"),
        settings=settings,
        replanner=None if cfg.get("replanner") is None else instantiate_part(cfg.replanner, "replanner"),
    )


# One loaded model + inference engine per process, reused by every episode a launcher worker
# runs: tracing costs ~1 s and TorchScript keeps ~60 MB of every traced graph alive (measured:
# a joblib worker grew to 11 GB over 170 episodes before this cache), so build once per key.
_POLICY_CACHE: dict = {}


def load_policy(cfg: DictConfig, robot, rate_hz: float):
    """A :class:`~odg.policy.runtime.PolicyRunner` for ``cfg.policy`` (model and engine cached
    per process; the runner, which holds the episode's frame tokens, is new each time)."""
    from odg.errors import CheckpointError
    from odg.policy.checkpoint import load_nomad
    from odg.policy.engine import make_engine
    from odg.policy.runtime import PolicyRunner

    pc = cfg.policy
    path = None if OmegaConf.is_missing(pc, "checkpoint") else pc.get("checkpoint")
    if path is None:
        raise CheckpointError(f"policy={pc.name}: set policy.checkpoint=/path/to/nomad.pth")
    engine, samples = str(pc.get("engine", "fast")), int(pc.num_samples)
    p = Path(str(path)).expanduser()
    stat = p.stat() if p.is_file() else None
    key = (str(p.resolve()), stat.st_mtime_ns if stat else None, stat.st_size if stat else None, engine, samples)
    if key not in _POLICY_CACHE:
        _POLICY_CACHE.clear()  # keep one: a sweep over checkpoints must not accumulate them
        model = load_nomad(path)  # raises the one-line CheckpointError for a missing/bad file
        _POLICY_CACHE[key] = (model, make_engine(model, engine, num_samples=samples))
    model, eng = _POLICY_CACHE[key]
    return PolicyRunner(model, num_samples=samples, num_diffusion_iters=int(pc.num_diffusion_iters),
                        max_v=robot.max_v, rate_hz=rate_hz, threads=pc.get("threads"), engine=eng)

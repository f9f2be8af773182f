"""The factory: every part of an episode built from a composed config.

Config groups are the registry: every option names its class or function with ``_target_``
and :func:`hydra.utils.instantiate` builds it, so a new guidance variant, selector or
environment is one class (or none) plus one YAML file. This module sits above what it builds
(sim, stages, policy, the loop's settings); nothing below it imports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from omegaconf import DictConfig, OmegaConf

from odg.errors import OdgError

if TYPE_CHECKING:
    from odg.control.execution import Execution
    from odg.control.mppi import MPPIPlanner
    from odg.eval.episode import EpisodeSettings, Scene
    from odg.eval.method import Method
    from odg.guidance.base import CostGuidance
    from odg.mapping.map_localization import Localizer
    from odg.mapping.obstacle_memory import ObstacleMemory
    from odg.planning.replan import Replanner
    from odg.selection.base import Selector
    from odg.sensors.model import Sensors
    from odg.sim.layout import Layout
    from odg.sim.world import OnboardCameraSpec, RobotSpec


@dataclass
class Parts:
    """Everything a config builds for an episode: the scene's parts (layout, mapper, planner,
    segmenter, robot, camera), the episode rules, and the method's stages before they are
    composed (:meth:`method`) with the policy, which only :func:`build_method` loads."""

    layout: "Layout"
    planner: Callable
    segmenter: Callable
    mapper: Callable
    robot: "RobotSpec"
    camera: "OnboardCameraSpec"
    settings: "EpisodeSettings"
    guidance: "CostGuidance"
    selector: "Selector"
    execution: "Execution"
    replanner: "Replanner"
    bev: Callable
    memory: "ObstacleMemory | None" = None  # None: the per-frame BEV (the paper)
    local_planner: "MPPIPlanner | None" = None  # None: the policy drives; else a classical planner
    sensors: "Sensors | None" = None  # None: ideal sensors (conf/sensors/ideal.yaml)
    localizer: "Localizer | None" = None  # None: dead reckoning (the paper); else a MapLocalizer (conf/localizer/map.yaml)

    def scene(self, path_index: int, episode_seed: int = 0) -> "Scene":
        """:func:`odg.eval.episode.prepare_scene` with these parts (the caller closes its world)."""
        from odg.eval.episode import prepare_scene

        return prepare_scene(self.layout, int(path_index), planner=self.planner, segmenter=self.segmenter,
                             mapper=self.mapper, robot=self.robot, camera=self.camera,
                             physics_hz=self.settings.physics_hz, episode_seed=int(episode_seed),
                             **({"sensors": self.sensors} if self.sensors is not None else {}))

    @property
    def needs_policy(self) -> bool:
        return self.local_planner is None

    def method(self, policy=None) -> "Method":
        """The composed method (:func:`odg.eval.method.compose_method`); ``policy`` is required
        unless a local planner drives."""
        from odg.eval.method import compose_method

        return compose_method(self.selector, robot=self.robot, policy=policy, guidance=self.guidance,
                              execution=self.execution, local_planner=self.local_planner,
                              replanner=self.replanner, memory=self.memory, bev=self.bev,
                              waypoint_index=self.settings.waypoint_index, localizer=self.localizer)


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
    from odg.control.execution import Execution
    from odg.eval.episode import EpisodeSettings
    from odg.planning.replan import NoReplanner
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
        planner=instantiate_part(cfg.planner, "planner"),
        segmenter=instantiate_part(cfg.segmenter, "segmenter"),
        mapper=instantiate_part(cfg.mapper.overhead, "mapper.overhead"),
        robot=instantiate_part(cfg.robot, "robot"),
        camera=instantiate_part(cfg.camera, "camera"),
        settings=settings,
        guidance=instantiate_part(cfg.guidance, "guidance"),
        selector=instantiate_part(cfg.selector, "selector"),
        execution=instantiate_part(cfg.execution, "execution") if cfg.get("execution") else Execution(),
        replanner=instantiate_part(cfg.replanner, "replanner") if cfg.get("replanner") else NoReplanner(),
        bev=instantiate_part(cfg.mapper.bev, "mapper.bev"),
        memory=instantiate_part(cfg.memory, "memory") if cfg.get("memory") else None,
        local_planner=instantiate_part(cfg.local_planner, "local_planner") if cfg.get("local_planner") else None,
        sensors=instantiate_part(cfg.sensors, "sensors") if cfg.get("sensors") else None,
        localizer=instantiate_part(cfg.localizer, "localizer") if cfg.get("localizer") else None,
    )


def build_method(cfg: DictConfig, parts: Parts) -> "Method":
    """``parts``' method, with the policy loaded (and cached per process) unless a local planner
    drives (``method=mppi`` needs no checkpoint)."""
    policy = load_policy(cfg, parts.robot, parts.settings.rate_hz) if parts.needs_policy else None
    return parts.method(policy)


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

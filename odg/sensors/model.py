"""The sensor model of an episode: which factors err, and by how much (``conf/sensors/``).

:class:`Sensors` is what the config builds; ``episode(seed)`` binds it to one episode: one
random stream per factor, seeded by ``(seed, factor)``, so a factor's draws do not change when
another factor is switched on or off. With every factor off (``sensors=ideal``) no stream is
made and every frame and command passes through untouched: the records are the ideal ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from odg.errors import OdgError
from odg.sensors.actuation import ActuationError, encoder_increments, speed_factors
from odg.sensors.calibration_error import CalibrationError, misregistration, perturbed
from odg.sensors.depth_noise import StereoDepthNoise, stereo_depth

__all__ = ["Sensors", "SensorEpisode"]

_STREAMS = {"onboard": 1, "overhead": 2, "calibration": 3, "actuation": 4}


def _typed(cls, value: Any, name: str):
    if value is None or isinstance(value, cls):
        return value
    try:
        return cls(**dict(value))
    except TypeError as e:
        raise OdgError(f"sensors.{name}: {e}") from None


@dataclass(frozen=True)
class Sensors:
    """Error levels of every sensor (None: ideal). ``scale`` multiplies every error level (the
    robustness sweep's level: 0 = ideal, 1 = as given, 2 = twice; the no-return ranges are not
    errors and stay as given, except at 0, where every factor is off)."""

    onboard: StereoDepthNoise | None = None  # the robot's stereo depth (the BEV's input)
    overhead: StereoDepthNoise | None = None  # the overhead camera's depth (the map's input)
    calibration: CalibrationError | None = None  # the overhead camera's pose error
    actuation: ActuationError | None = None  # command latency and wheel-speed error
    scale: float = 1.0

    def __post_init__(self):
        for name, cls in (("onboard", StereoDepthNoise), ("overhead", StereoDepthNoise),
                          ("calibration", CalibrationError), ("actuation", ActuationError)):
            v = _typed(cls, getattr(self, name), name)
            if v is not None and self.scale != 1.0:
                v = v.scaled(float(self.scale)) if self.scale > 0 else None
            object.__setattr__(self, name, None if v is None or v.ideal else v)
        if self.scale < 0:
            raise OdgError(f"sensors.scale must be >= 0, got {self.scale}")
        object.__setattr__(self, "scale", 1.0)  # applied above

    @property
    def ideal(self) -> bool:
        return self.onboard is None and self.overhead is None and self.calibration is None and self.actuation is None

    def episode(self, seed: int) -> "SensorEpisode":
        if self.ideal:
            return SensorEpisode(self)
        rngs = {k: np.random.default_rng(np.random.SeedSequence([int(seed), sid])) for k, sid in _STREAMS.items()}
        return SensorEpisode(self, rngs)


@dataclass
class SensorEpisode:
    """:class:`Sensors` bound to an episode: it degrades each frame and command as it passes,
    and keeps what :meth:`record` reports."""

    sensors: Sensors
    rngs: dict = field(default_factory=dict)
    _overhead: list = field(default_factory=list)
    _onboard_invalid: list = field(default_factory=list)
    _factors: list = field(default_factory=list)

    @property
    def ideal(self) -> bool:
        return self.sensors.ideal

    @property
    def actuation(self) -> ActuationError | None:
        return self.sensors.actuation

    def overhead_frame(self, frame):
        """An overhead :class:`~odg.sim.world.DepthFrame` as the real camera would give it: noisy
        depth, and the believed (wrong) calibration in place of the true one."""
        s = self.sensors
        if s.overhead is None and s.calibration is None:
            return frame
        depth, invalid = frame.depth, None
        if s.overhead is not None:
            depth, invalid = stereo_depth(frame.depth, frame.intrinsics.fx, s.overhead, self.rngs["overhead"])
        calib, pose_error, mis = frame.calibration, None, None
        if s.calibration is not None:
            calib, pose_error = perturbed(frame.calibration, s.calibration, self.rngs["calibration"])
            mis = misregistration(frame.depth, frame.intrinsics, frame.calibration, calib)
        self._overhead.append({"pose_error": pose_error, "misregistration": mis,
                               "invalid_frac": None if invalid is None else round(invalid, 4)})
        return replace(frame, depth=depth, calibration=calib)

    def onboard_frame(self, frame):
        """An :class:`~odg.sim.world.OnboardFrame` whose depth the stereo model degraded (the
        RGB, which the policy sees, is untouched)."""
        noise = self.sensors.onboard
        if noise is None:
            return frame
        d = frame.depth
        depth, invalid = stereo_depth(d.depth, d.intrinsics.fx, noise, self.rngs["onboard"])
        self._onboard_invalid.append(invalid)
        return replace(frame, depth=replace(d, depth=depth))

    def drive(self) -> tuple[float, float]:
        """This control period's speed factors (1 + e_v, 1 + e_w); (1, 1) without actuation error."""
        a = self.sensors.actuation
        if a is None or (a.speed_error_std == 0 and a.turn_error_std == 0):
            return (1.0, 1.0)
        f = speed_factors(a, self.rngs["actuation"])
        self._factors.append(f)
        return f

    @staticmethod
    def encoders(increments: np.ndarray, factors: tuple[float, float]) -> np.ndarray:
        return increments if factors == (1.0, 1.0) else encoder_increments(increments, factors)

    def record(self) -> dict:
        """What the sensors did this episode (empty with ideal sensors: the records stay as they were)."""
        if self.ideal:
            return {}
        s = self.sensors
        out: dict = {"levels": {k: (None if getattr(s, k) is None else vars(getattr(s, k)).copy())
                                for k in ("onboard", "overhead", "calibration", "actuation")}}
        if self._overhead:
            out["overhead"] = self._overhead
        if self._onboard_invalid:
            v = np.asarray(self._onboard_invalid)
            out["onboard_invalid_frac"] = {"mean": round(float(v.mean()), 4), "max": round(float(v.max()), 4)}
        if self._factors:
            f = np.asarray(self._factors)
            out["speed_factor"] = {"v_mean": round(float(f[:, 0].mean()), 4), "v_std": round(float(f[:, 0].std()), 4),
                                   "w_mean": round(float(f[:, 1].mean()), 4), "w_std": round(float(f[:, 1].std()), 4)}
        return out

"""A drive that does not do exactly what it is told, and odometry that does not notice.

* **Latency.** A command reaches the wheels ``latency_periods`` control periods late (0 to 1: a
  fraction of the period; the previous command runs until then). Real stacks add 50-150 ms
  between the image and the motor (camera exposure and transfer, inference, the ROS bridge).
* **Wheel-speed error (slip).** Each control period the body's speed and turn rate are the
  commanded ones times (1 + e_v) and (1 + e_w), e ~ N(0, σ) drawn per period; the wheel
  encoders report the commanded wheel motion, so the odometry integrates the motion divided by
  those factors: it does not see the error.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from odg.errors import OdgError

__all__ = ["ActuationError", "speed_factors", "encoder_increments"]


@dataclass(frozen=True)
class ActuationError:
    latency_periods: float = 0.0  # in [0, 1]
    speed_error_std: float = 0.0  # σ of e_v, relative
    turn_error_std: float = 0.0  # σ of e_w, relative

    def __post_init__(self):
        if not 0.0 <= self.latency_periods <= 1.0:
            raise OdgError(f"sensors.actuation.latency_periods is in [0, 1] control periods, got {self.latency_periods}")
        if self.speed_error_std < 0 or self.turn_error_std < 0:
            raise OdgError("sensors.actuation: error stds must be >= 0")

    @property
    def ideal(self) -> bool:
        return self.latency_periods == 0 and self.speed_error_std == 0 and self.turn_error_std == 0

    def scaled(self, k: float) -> "ActuationError":
        return replace(self, latency_periods=min(1.0, self.latency_periods * k), speed_error_std=self.speed_error_std * k,
                       turn_error_std=self.turn_error_std * k)


def speed_factors(error: ActuationError, rng: np.random.Generator) -> tuple[float, float]:
    """(1 + e_v, 1 + e_w) for one control period (two draws, always made; floored at 0.05: a
    wheel does not run backwards from slip)."""
    e = rng.standard_normal(2)
    return (max(0.05, 1.0 + error.speed_error_std * float(e[0])), max(0.05, 1.0 + error.turn_error_std * float(e[1])))


def encoder_increments(increments: np.ndarray, factors: tuple[float, float]) -> np.ndarray:
    """Body-frame increments (n, 3) as the encoders report them: the true motion divided by
    the period's speed factors."""
    out = np.array(increments, dtype=np.float64, copy=True)
    out[:, :2] /= factors[0]
    out[:, 2] /= factors[1]
    return out

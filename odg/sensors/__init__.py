"""Sensors that err like real ones (beyond the paper, which simulates perfect ones).

Each stage of the pipeline reads a sensor through one of these models: the onboard stereo depth
(:mod:`.depth_noise`), the overhead camera's depth and calibration (:mod:`.calibration_error`),
and the drive (:mod:`.actuation`). :class:`~.model.Sensors` is the config entry point
(``sensors=ideal`` by default: every factor off, records bit-identical to the ideal sensors);
it binds one random stream per factor to an episode seed (:class:`~.model.SensorEpisode`).
"""

from odg.sensors.actuation import ActuationError
from odg.sensors.calibration_error import CalibrationError
from odg.sensors.depth_noise import StereoDepthNoise
from odg.sensors.model import SensorEpisode, Sensors

__all__ = ["ActuationError", "CalibrationError", "SensorEpisode", "Sensors", "StereoDepthNoise"]

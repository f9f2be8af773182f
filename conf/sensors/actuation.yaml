# One factor of sensors=realistic at its level: command latency and wheel-speed error only (the robustness sweep's factor); values and sources: realistic.yaml.
#   python run.py ... sensors=actuation sensors.scale=0.5
_target_: odg.sensors.Sensors
scale: 1.0
actuation:
  latency_periods: 0.5
  speed_error_std: 0.05
  turn_error_std: 0.05

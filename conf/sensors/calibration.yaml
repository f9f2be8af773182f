# One factor of sensors=realistic at its level: the overhead camera's calibration error only (the robustness sweep's factor); values and sources: realistic.yaml.
#   python run.py ... sensors=calibration sensors.scale=0.5
_target_: odg.sensors.Sensors
scale: 1.0
calibration:
  translation_std_m: 0.02
  rotation_std_deg: 0.3

# One factor of sensors=realistic at its level: the overhead camera's depth noise only (the robustness sweep's factor); values and sources: realistic.yaml.
#   python run.py ... sensors=overhead sensors.scale=0.5
_target_: odg.sensors.Sensors
scale: 1.0
overhead:
  range_std_m: 0.017
  min_range_m: 0.5
  edge_dropout: 0.5
  edge_rel_jump: 0.05
  speckle: 0.0

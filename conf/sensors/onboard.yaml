# One factor of sensors=realistic at its level: the onboard stereo depth only (the robustness sweep's factor); values and sources: realistic.yaml.
#   python run.py ... sensors=onboard sensors.scale=0.5
_target_: odg.sensors.Sensors
scale: 1.0
onboard:
  baseline_m: 0.075
  disparity_std_px: 0.043
  min_range_m: 0.2
  max_range_m: 12.0
  edge_dropout: 0.5
  edge_rel_jump: 0.05
  lowtex_dropout: 0.05
  patch_px: 8
  speckle: 0.002
  median_px: 5

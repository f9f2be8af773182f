# Every sensor factor at a stated level (docs/sensors.md gives the sources):
#   python run.py method=odg_full env=randobs sensors=realistic
#   python run.py ... sensors=realistic sensors.scale=2      (every error level doubled)
_target_: odg.sensors.Sensors
scale: 1.0
onboard:           # the robot's OAK-D stereo depth, as the BEV sees it
  baseline_m: 0.075          # OAK-D: 7.5 cm stereo baseline
  disparity_std_px: 0.043    # Luxonis: depth error < 2 % below 4 m; with b = 7.5 cm and this 160-px camera's f = 114 px: 0.02 * 4 m = 4^2 * s_d / (114 * 0.075)
  min_range_m: 0.2           # OAK-D with extended disparity at 400P: ~0.2 m
  max_range_m: 12.0          # OAK-D's stated ideal range 0.7-12 m (beyond: no return)
  edge_dropout: 0.5          # half the pixels at a depth edge fail the left-right check
  edge_rel_jump: 0.05
  lowtex_dropout: 0.05       # 5 % of the image (8-px patches) without a stereo match
  patch_px: 8
  speckle: 0.002             # raw stereo mismatches, a few per thousand pixels
  median_px: 5               # the OAK-D's on-device median filter (DepthAI MedianFilter.KERNEL_5x5; its 7x7 is stronger, OpenCV's float median stops at 5)
overhead:          # the overhead camera: a time-of-flight depth camera (the paper names none; docs/sensors.md says why not stereo)
  range_std_m: 0.017         # Azure Kinect DK: random error sigma <= 17 mm
  min_range_m: 0.5           # Azure Kinect DK NFOV: from 0.5 m (its far limit, 3.9-5.5 m, is not applied: the simulated mount is higher than a ceiling)
  edge_dropout: 0.5          # flying pixels at depth edges, removed by the sensor's filter
  edge_rel_jump: 0.05
  speckle: 0.0               # multipath and flying pixels are invalidated by the sensor's own filter (edge_dropout), not reported false
calibration:       # the overhead camera's extrinsics, from a one-time calibration
  translation_std_m: 0.02    # "off by a few cm"
  rotation_std_deg: 0.3      # "and tenths of a degree"
actuation:
  latency_periods: 0.5       # 125 ms at 4 Hz: exposure + transfer + inference + the ROS bridge (50-150 ms)
  speed_error_std: 0.05      # 5 % velocity tracking error / wheel slip per control period, unseen by the encoders
  turn_error_std: 0.05

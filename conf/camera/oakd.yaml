# OAK-D-like onboard RGB-D camera: RGB to the policy, depth to the traversability map.
_target_: odg.sim.world.OnboardCameraSpec
width: 160
height: 120
hfov_deg: 70.0
mount_xyz: [0.18, 0.0, 0.25]
pitch_deg: 10.0
near: 0.05
far: 12.0

# Height-band mapping of the overhead depth frame (§3.1) and the onboard BEV (§3.3.2).
overhead:
  _target_: odg.mapping.overhead.overhead_occupancy
  _partial_: true
  h_lo: -0.05
  h_hi: 0.08
  h_ceil: 2.5
  resolution: 0.05
bev:
  _target_: odg.mapping.bev.traversability_bev
  _partial_: true
  tau_f: 0.08
  z_min: 0.1
  z_max: 2.0
  resolution: 0.05
  margin: 0.05

# @package _global_
# Default numerics: the fast policy engine (U-Net as GEMMs; equal to the eager model to float
# rounding) and closed-form guidance gradients. See odg/policy/engine.py.
policy:
  engine: fast
guidance:
  autograd: false

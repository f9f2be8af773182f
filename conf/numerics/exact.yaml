# @package _global_
# Bit-exact numerics: the networks traced but computing exactly what the eager modules compute,
# guidance gradients by autograd. Reproduces runs made before the fast engine (commit 4e9d756 and
# earlier, e.g. docs/results/archive/reference_4e9d756/results.csv) bit for bit, at about half the speed:
#   python run.py -m +sweep=paper numerics=exact
policy:
  engine: exact
guidance:
  autograd: true

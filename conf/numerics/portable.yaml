# @package _global_
# Portable numerics: the fast engine with the float kernels pinned to their AVX2 code paths
# (odg/numerics_env.py: ATen, oneDNN and MKL's conditional numerical reproducibility), set before
# torch loads, so the same commit gives the same records on any x86-64 CPU with AVX2 (Intel with
# or without AVX512/AMX, AMD). Records carry the values in provenance.numerics_env. Its cost:
# docs/performance.md.
#   python run.py -m +sweep=paper numerics=portable hydra/launcher=joblib
policy:
  engine: fast
guidance:
  autograd: false
numerics_env:
  ATEN_CPU_CAPABILITY: avx2
  ONEDNN_MAX_CPU_ISA: AVX2
  MKL_CBWR: AVX2,STRICT

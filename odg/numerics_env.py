"""The process environment that pins the policy's float kernels (``numerics=portable``).

The same commit's records differ between CPUs because the float kernels dispatch by instruction
set: ATen's vectorised element-wise ops (AVX2 or AVX512), oneDNN's convolutions (up to AMX), and
MKL's GEMMs, which pick their own code path per CPU (another on AMD than on Intel). The closed
loop amplifies a last bit. Three variables pin them, all read once when torch loads its
libraries, so they are set here before anything imports torch:

* ``ATEN_CPU_CAPABILITY=avx2``: ATen's kernels at AVX2;
* ``ONEDNN_MAX_CPU_ISA=AVX2``: oneDNN at AVX2 (no AVX512, no AMX);
* ``MKL_CBWR=AVX2,STRICT``: MKL's conditional numerical reproducibility on its AVX2 code path,
  strict (bitwise, whatever the alignment).

Every x86-64 CPU of the last decade has AVX2. Records carry the values in ``provenance``. This
module imports no torch.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping

from odg.errors import OdgError

#: the variables a numerics preset may set (and that provenance records)
KEYS = ("ATEN_CPU_CAPABILITY", "ONEDNN_MAX_CPU_ISA", "MKL_CBWR")

_applied: dict[str, str] = {}


def apply_numerics_env(env: Mapping | None) -> None:
    """Set ``env`` (a preset's ``numerics_env``; None or empty: leave the process as it is) in
    ``os.environ`` before torch loads. A process whose torch already loaded under other settings
    (a sweep mixing presets in one worker) is a one-line error, never a silent mix."""
    want = {str(k): str(v) for k, v in (env or {}).items()}
    unknown = sorted(set(want) - set(KEYS))
    if unknown:
        raise OdgError(f"numerics_env: unknown variable(s) {', '.join(unknown)}; known: {', '.join(KEYS)}")
    if "torch" in sys.modules:
        if want != _applied:
            raise OdgError("numerics_env: torch is already loaded in this process under other settings "
                           f"({_applied or 'none'}); run a sweep with one numerics preset")
        return
    os.environ.update(want)
    _applied.clear()
    _applied.update(want)


def current() -> dict[str, str | None]:
    """The values of :data:`KEYS` in this process (None: unset), for the record's provenance."""
    return {k: os.environ.get(k) for k in KEYS}

"""numerics=portable (odg/numerics_env.py): the float kernels pinned to their AVX2 paths before
torch loads, recorded in provenance; a process whose torch loaded under other settings refuses."""

from __future__ import annotations

import json
import pytest

from conftest import run_cli
from odg.errors import OdgError
from odg.eval.provenance import cpu_flags
from odg.numerics_env import KEYS, apply_numerics_env, current

PORTABLE = {"ATEN_CPU_CAPABILITY": "avx2", "ONEDNN_MAX_CPU_ISA": "AVX2", "MKL_CBWR": "AVX2,STRICT"}


def _has_avx2() -> bool:
    return "avx2" in (cpu_flags() or set())


def test_torch_loaded_under_other_settings_is_one_line():
    import torch  # noqa: F401  (this test process has torch)

    apply_numerics_env(None)  # nothing asked, nothing set: fine
    apply_numerics_env({})
    with pytest.raises(OdgError, match="torch is already loaded in this process under other settings"):
        apply_numerics_env(PORTABLE)


def test_unknown_variable_is_one_line():
    with pytest.raises(OdgError, match="unknown variable.*OMP_NUM_THREADS; known: ATEN_CPU_CAPABILITY"):
        apply_numerics_env({"OMP_NUM_THREADS": "1"})


def test_provenance_names_the_variables():
    assert set(current()) == set(KEYS)


@pytest.mark.cli
@pytest.mark.skipif(not _has_avx2(), reason="the portable preset pins AVX2 kernels")
def test_portable_run_sets_them_before_torch_loads_and_records_them(tiny_conf_dir, tiny_checkpoint, tmp_path):
    out = tmp_path / "run"
    r = run_cli(["run.py", f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny", f"policy.checkpoint={tiny_checkpoint}",
                 "episode.time_budget_s=0.5", "plot=false", "numerics=portable", f"hydra.run.dir={out}"],
                env={k: None for k in KEYS})
    assert r.returncode == 0, r.stderr[-2000:]
    prov = json.loads((out / "episode.json").read_text())["provenance"]
    assert prov["numerics_env"] == PORTABLE
    assert prov["torch_cpu_capability"] == "AVX2"  # ATen dispatched at AVX2, whatever the CPU has

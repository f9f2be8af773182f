"""An episode record's provenance block (odg/eval/provenance.py) and what compare_policies says of it."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from conftest import ROOT
from odg.eval.provenance import differences, provenance


def test_block_names_this_checkout_and_its_libraries():
    import numpy
    import torch

    p = provenance()
    assert p["packages"]["torch"] == torch.__version__ and p["packages"]["numpy"] == numpy.__version__
    assert p["cpu"] and p["python"].count(".") == 2
    assert p["torch_cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    if shutil.which("git") and (ROOT / ".git").exists():
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
        assert p["commit"] == head and isinstance(p["dirty"], bool)


def test_differences_list_what_changed_and_mixed_sides():
    base = {"commit": "a", "cpu": "X", "packages": {"torch": "2.13.0", "numpy": "2.4.6"}, "torch_threads": 1}
    same = [{"provenance": base}, {"provenance": base}]
    assert differences(same, same) == {}
    other_cpu = [{"provenance": dict(base, cpu="Y")}]
    newer_numpy = [{"provenance": dict(base, packages=dict(base["packages"], numpy="2.5.0"))}]
    assert differences(same, other_cpu) == {"cpu": (["X"], ["Y"])}
    assert differences(same, newer_numpy) == {"packages.numpy": (["2.4.6"], ["2.5.0"])}
    # a sweep made on two machines is flagged even if the other side has both too
    mixed = same + other_cpu
    assert differences(mixed, mixed) == {"cpu": (["X", "Y"], ["X", "Y"])}
    # records made before the block: every key reads None on that side
    assert differences([{}], same)["commit"] == (["None"], ["a"])


@pytest.mark.parametrize("recorded", [False, True])
def test_compare_policies_note(recorded):
    import importlib.util

    spec = importlib.util.spec_from_file_location("compare_policies", ROOT / "runners/compare_policies.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    if not recorded:
        assert "Neither run recorded" in mod.provenance_note(([{}], [{}]), ("v1", "v10"))
        return
    a = [{"provenance": {"commit": "a", "cpu": "X"}}]
    b = [{"provenance": {"commit": "b", "cpu": "X"}}]
    assert "one commit, the same libraries and CPU" in mod.provenance_note((a, a), ("v1", "v10"))
    note = mod.provenance_note((a, b), ("v1", "v10"))
    assert "- `commit`: v1 a; v10 b" in note and "cpu" not in note

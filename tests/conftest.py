"""Shared fixtures: a tiny layout kept outside the repo and a tiny checkpoint of the NoMaD tree."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("WANDB_MODE", "disabled")

TINY_ENV = """\
name: tiny
room: {size: [3.0, 2.4], wall_height: 1.5}
furniture:
  - {kind: box, center: [1.5, 0.5], size: [0.4, 0.4], height: 0.5}
post_map_obstacles:
  fixed: []
  random: {count: 1, seed: 0, min_clearance_to_start_goal: 0.5}
paths:
  - {start: [0.5, 1.4, 0], goal: [2.5, 1.4]}
  - {start: [0.5, 0.5, 90], goal: [2.5, 0.6]}
"""


@pytest.fixture(scope="session")
def tiny_conf_dir(tmp_path_factory) -> Path:
    """A user config dir (for hydra.searchpath) holding env/tiny.yaml."""
    d = tmp_path_factory.mktemp("userconf")
    (d / "env").mkdir()
    (d / "env" / "tiny.yaml").write_text(TINY_ENV)
    return d


@pytest.fixture(scope="session")
def tiny_checkpoint(tmp_path_factory) -> Path:
    """A small random-weight checkpoint in the official format (+ sidecar)."""
    import torch

    from odg.policy.checkpoint import save_nomad
    from odg.policy.nomad import build_nomad

    torch.manual_seed(0)
    model = build_nomad(width_coefficient=0.1, depth_coefficient=0.1, mha_num_attention_layers=1)
    path = tmp_path_factory.mktemp("ckpt") / "tiny.pth"
    save_nomad(model, path, metadata={"note": "test"}, half=True)
    return path


@pytest.fixture(scope="session")
def tiny_multirun(tiny_conf_dir, tiny_checkpoint, tmp_path_factory):
    """One real multirun through ``python run.py -m`` (in this process: :func:`run_main`), shared by
    the tests that read a finished sweep (resume, results.csv, progress lines and status files):
    methods nomad and odg_full on the tiny layout, 0.5 s each, in batches of one job. ``.dir`` the sweep dir, ``.result``
    the CompletedProcess, ``.common`` the overrides besides the method and the sweep dir. Read it;
    a test that writes into a sweep copies it first."""
    from types import SimpleNamespace

    sweep = tmp_path_factory.mktemp("tiny_multirun") / "sweep"
    common = [f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny", f"policy.checkpoint={tiny_checkpoint}",
              "episode.time_budget_s=0.5"]
    # one job per batch, as the big sweeps run (conf/sweep/barn.yaml): progress, results.csv and
    # resume are those of the whole sweep, not of its last batch
    r = run_main(["run.py", "-m", *common, "method=nomad,odg_full", f"hydra.sweep.dir={sweep}",
                  "hydra.sweeper.max_batch_size=1"])
    return SimpleNamespace(dir=sweep, result=r, common=common)


def load_runner(name: str):
    """Import ``runners/<name>.py`` as a module (the runners are scripts, not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"runner_{name}", ROOT / "runners" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_cli(args: list[str], cwd: Path = ROOT, timeout: float = 300, env: dict | None = None):
    """``python <args>`` in a fresh interpreter (what a user types). Costs a torch + Hydra import
    (seconds): tests of the command-line contract itself only (marked ``cli``); the others use
    :func:`run_main`."""
    import subprocess

    full = _cli_env(env)
    return subprocess.run([sys.executable, *args], cwd=cwd, env=full, capture_output=True, text=True,
                          timeout=timeout)


def _cli_env(env: dict | None) -> dict:
    """The environment a test's command runs in: wandb off, Hydra's short errors, no ODG_DEBUG;
    then ``env`` (a value of None removes that variable)."""
    full = dict(os.environ, WANDB_MODE="disabled", HYDRA_FULL_ERROR="0")
    full.pop("ODG_DEBUG", None)
    for k, v in (env or {}).items():
        if v is None:
            full.pop(k, None)
        else:
            full[k] = v
    return full


# Python's own warning filters at start-up (no -W, no PYTHONWARNINGS): what a fresh `python run.py` shows
_PYTHON_DEFAULT_WARNING_FILTERS = (("default", DeprecationWarning, "__main__"), ("ignore", DeprecationWarning, ""),
                                   ("ignore", PendingDeprecationWarning, ""), ("ignore", ImportWarning, ""),
                                   ("ignore", ResourceWarning, ""))


def run_main(args: list[str], cwd: Path = ROOT, timeout: float | None = None, env: dict | None = None):
    """``python <args>`` (a script, or ``-m module``) run in this process, as :func:`run_cli` runs
    it in a new one, and the same :class:`subprocess.CompletedProcess` back: the script runs as
    ``__main__`` with that ``sys.argv``, ``cwd`` and environment; file descriptors 1 and 2 go to
    files (what C code prints is caught too), Python's start-up warning filters apply and
    warnings print to stderr, log records without a handler reach stderr (logging's last
    resort), ``SystemExit`` gives the exit code and any other exception prints its traceback and
    exit code 1, as the interpreter does; afterwards Hydra's run state (``HydraConfig``, which
    odg.sim.layout reads, and ``JobRuntime``) is as before. What the process would have built once
    (torch, Hydra, the policy cache) is already here: a test pays for the command, not for the
    start-up.
    ``timeout`` is accepted for :func:`run_cli`'s signature and not enforced."""
    import contextlib
    import io
    import logging
    import runpy
    import subprocess
    import tempfile
    import traceback
    import warnings

    from hydra.core.hydra_config import HydraConfig
    from hydra.core.utils import JobRuntime

    full = _cli_env(env)
    module = args[1] if args[0] == "-m" else None
    rest = args[2:] if module else args[1:]
    script = None if module else (Path(cwd) / args[0])
    saved = dict(argv=sys.argv[:], path=sys.path[:], environ=dict(os.environ), cwd=os.getcwd(),
                 stdout=sys.stdout, stderr=sys.stderr)
    root_log = logging.getLogger()
    saved_log = (root_log.handlers[:], root_log.level)
    saved_hydra = HydraConfig.instance().cfg, JobRuntime.instance().conf
    saved_module = sys.modules.get(module) if module else None
    code = 0
    with tempfile.TemporaryFile() as out_f, tempfile.TemporaryFile() as err_f:
        for s in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                s.flush()
        fd_saved = os.dup(1), os.dup(2)
        try:
            os.dup2(out_f.fileno(), 1)
            os.dup2(err_f.fileno(), 2)
            sys.stdout = io.TextIOWrapper(io.FileIO(1, "w", closefd=False), encoding="utf-8", line_buffering=True)
            sys.stderr = io.TextIOWrapper(io.FileIO(2, "w", closefd=False), encoding="utf-8",
                                          errors="backslashreplace", line_buffering=True)
            os.environ.clear()
            os.environ.update(full)
            os.chdir(cwd)
            sys.argv = [str(script) if script else module, *rest]
            sys.path.insert(0, str(script.parent) if script else str(Path(cwd)))
            root_log.handlers[:] = []  # pytest's capture handlers: a real process has none
            with warnings.catch_warnings():
                warnings.resetwarnings()
                for action, category, mod in reversed(_PYTHON_DEFAULT_WARNING_FILTERS):
                    warnings.filterwarnings(action, category=category, module=mod)
                try:
                    if module:
                        sys.modules.pop(module, None)  # as in a fresh `python -m`: no "found in sys.modules"
                        runpy.run_module(module, run_name="__main__", alter_sys=True)
                    else:
                        runpy.run_path(str(script), run_name="__main__")
                except SystemExit as e:
                    if e.code is None:
                        code = 0
                    elif isinstance(e.code, int):
                        code = e.code
                    else:
                        print(e.code, file=sys.stderr)
                        code = 1
                except KeyboardInterrupt:
                    raise
                except BaseException:  # noqa: BLE001 - the interpreter's own top-level handler
                    traceback.print_exc(file=sys.stderr)
                    code = 1
        finally:
            for s in (sys.stdout, sys.stderr):
                with contextlib.suppress(Exception):
                    s.flush()
            sys.stdout, sys.stderr = saved["stdout"], saved["stderr"]
            os.dup2(fd_saved[0], 1)
            os.dup2(fd_saved[1], 2)
            os.close(fd_saved[0])
            os.close(fd_saved[1])
            sys.argv[:] = saved["argv"]
            sys.path[:] = saved["path"]
            os.environ.clear()
            os.environ.update(saved["environ"])
            os.chdir(saved["cwd"])
            root_log.handlers[:] = saved_log[0]
            root_log.setLevel(saved_log[1])
            HydraConfig.instance().cfg, JobRuntime.instance().conf = saved_hydra
            if saved_module is not None:
                sys.modules[module] = saved_module
            _clear_global_hydra()
        out_f.seek(0)
        err_f.seek(0)
        stdout = out_f.read().decode("utf-8", "replace")
        stderr = err_f.read().decode("utf-8", "replace")
    return subprocess.CompletedProcess([sys.executable, *args], code, stdout, stderr)


def _clear_global_hydra() -> None:
    """Hydra clears its global state after a run; not if it failed before (a later compose would refuse)."""
    from hydra.core.global_hydra import GlobalHydra

    if GlobalHydra.instance().is_initialized():
        GlobalHydra.instance().clear()

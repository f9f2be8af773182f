"""Entry-point helpers: user errors as one line on stderr, tracebacks only on request."""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

from odg.errors import OdgError


def debug_enabled() -> bool:
    return os.environ.get("HYDRA_FULL_ERROR") == "1" or os.environ.get("ODG_DEBUG") == "1"


@contextlib.contextmanager
def user_errors():
    """Turn an :class:`OdgError` into ``error: <message>`` on stderr and exit code 2."""
    try:
        yield
    except OdgError as e:
        if debug_enabled():
            raise
        print(f"error: {e}", file=sys.stderr, flush=True)
        sys.exit(2)


def _searchpath_dirs(argv: list[str]) -> list[Path]:
    """Directories of ``hydra.searchpath=[file://...]`` overrides (user config dirs)."""
    dirs = []
    for a in argv:
        if a.lstrip("+").startswith("hydra.searchpath="):
            for item in a.split("=", 1)[1].strip("[]").split(","):
                item = item.strip().strip("'\"")
                if item.startswith("file://"):
                    dirs.append(Path(item[len("file://"):]))
    return dirs


def _yaml_problem(f: Path) -> str | None:
    import yaml

    try:
        yaml.safe_load(f.read_text())
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        return f"{f}: not valid YAML{line}: {getattr(e, 'problem', None) or e}"
    return None


def check_group_choices(argv: list[str], conf_dir: Path) -> str | None:
    """One-line message for a command-line choice of a config group that does not exist
    (``method=bogus``), checked before Hydra composes (whose message spans many lines)."""
    roots = [conf_dir, *_searchpath_dirs(argv)]
    for a in argv:
        if a.startswith("-") or "=" not in a or a.startswith(("hydra.", "hydra/", "~")):
            continue
        key, val = a.split("=", 1)
        key = key.lstrip("+")
        if not any((r / key).is_dir() for r in roots) or val in ("", "null"):
            continue
        for choice in val.split(","):
            choice = choice.strip()
            if choice.startswith(("choice(", "range(", "glob(")):
                continue
            files = [r / key / f"{choice}.yaml" for r in roots if (r / key / f"{choice}.yaml").is_file()]
            if files:
                problem = _yaml_problem(files[-1])  # a later search-path entry wins in Hydra
                if problem:
                    return problem
                continue
            options = sorted({p.stem for r in roots if (r / key).is_dir() for p in (r / key).glob("*.yaml")})
            hint = "" if len(roots) > 1 or key != "env" else (
                "; for a layout outside the repo add hydra.searchpath=[file:///abs/dir] with /abs/dir/env/<name>.yaml")
            return f"unknown {key} {choice!r}; choose one of: {', '.join(options)}{hint}"
    return None


def _static_dir_prefix(value: str) -> Path | None:
    """The leading part of a Hydra output-dir value that holds no interpolation:
    ``outputs/${now:%Y-%m-%d}/x`` -> ``outputs``; ``/tmp/runs/a`` -> ``/tmp/runs/a``."""
    value = value.strip().strip("'\"")
    if "${" in value:
        value = value[: value.index("${")]
        value = value[: value.rfind("/") + 1] if "/" in value else ""
    value = value.rstrip("/") or ("/" if value.startswith("/") else "")
    return Path(value) if value else None


def _config_output_dir(conf_dir: Path, key: str) -> str | None:
    """``hydra.run.dir`` / ``hydra.sweep.dir`` as written in ``<conf_dir>/config.yaml``."""
    try:
        import yaml

        node = yaml.safe_load((conf_dir / "config.yaml").read_text()) or {}
        v = node.get("hydra", {}).get(key, {}).get("dir")
        return v if isinstance(v, str) else None
    except Exception:  # noqa: BLE001 - only a pre-check; Hydra reports its own errors
        return None


def check_output_dir(argv: list[str], conf_dir: Path) -> str | None:
    """One-line message when the run dir (or, with ``-m``, the sweep dir) cannot be created or
    written. Hydra creates it before any of our code runs and fails with a traceback."""
    multirun = any(a in ("-m", "--multirun") for a in argv)
    key = "sweep" if multirun else "run"
    value = None
    for a in argv:
        k, _, v = a.lstrip("+").partition("=")
        if k == f"hydra.{key}.dir" and _:
            value = v
    other_config = any(a.split("=", 1)[0] in ("--config-name", "-cn", "--config-path", "-cp", "--config-dir", "-cd")
                       for a in argv)
    if value is None and not other_config:  # another primary config may set another dir
        value = _config_output_dir(conf_dir, key)
    if value is None:
        return None
    target = _static_dir_prefix(value)
    if target is None:
        return None
    hint = f"set hydra.{key}.dir=<a writable dir>"
    p = target if target.is_absolute() else Path.cwd() / target
    while not p.exists() and p != p.parent:  # the first ancestor that exists decides
        if p.is_symlink():  # a dangling link cannot be created through
            return f"output dir {value} cannot be created: {p} is a broken link; {hint}"
        p = p.parent
    if not p.is_dir():
        return f"output dir {value} cannot be created: {p} is not a directory; {hint}"
    if not os.access(p, os.W_OK | os.X_OK):
        return f"output dir {value} is not writable: no write permission on {p}; {hint}"
    return None


def ensure_writable_dir(out_dir: Path) -> None:
    """Create ``out_dir`` and check that a file can be written there, or raise one line."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / ".write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise OdgError(f"output dir {out_dir} is not writable ({e.strerror}); set hydra.run.dir=<a writable dir>") from None


def guard_cli(conf_dir: Path) -> None:
    """Exit with one line for an unknown config-group choice on the command line, or for an
    output dir that cannot be written (checked before Hydra creates it)."""
    if debug_enabled():
        return
    argv = sys.argv[1:]
    if any(a in ("-h", "--help", "--hydra-help", "--version", "--cfg", "-c", "--info", "-i",
                 "--shell-completion", "-sc") or a.startswith(("--cfg=", "--info=")) for a in argv):
        msg = check_group_choices(argv, conf_dir)  # nothing is written: skip the dir check
    else:
        msg = check_group_choices(argv, conf_dir) or check_output_dir(argv, conf_dir)
    if msg is not None:
        print(f"error: {msg}", file=sys.stderr, flush=True)
        sys.exit(2)

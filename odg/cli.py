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
    dirs = []
    for a in argv:
        if a.startswith("hydra.searchpath="):
            for item in a.split("=", 1)[1].strip("[]").split(","):
                item = item.strip().strip("'\"")
                if item.startswith("file://"):
                    dirs.append(Path(item[len("file://"):]))
    return dirs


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
            if choice.startswith(("choice(", "range(", "glob(")) or any((r / key / f"{choice}.yaml").is_file() for r in roots):
                continue
            options = sorted({p.stem for r in roots if (r / key).is_dir() for p in (r / key).glob("*.yaml")})
            return f"unknown {key} {choice!r}; choose one of: {', '.join(options)}"
    return None


def guard_cli(conf_dir: Path) -> None:
    """Exit with one line for an unknown config-group choice on the command line."""
    msg = check_group_choices(sys.argv[1:], conf_dir)
    if msg is not None and not debug_enabled():
        print(f"error: {msg}", file=sys.stderr, flush=True)
        sys.exit(2)

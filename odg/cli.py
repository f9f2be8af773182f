"""Entry-point helpers: user errors as one line on stderr, tracebacks only on request."""

from __future__ import annotations

import contextlib
import os
import sys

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

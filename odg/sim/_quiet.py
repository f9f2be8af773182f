"""pybullet, imported and connected without its C-level chatter.

The extension prints a "pybullet build time" banner to stderr on import and ``argv[0]=`` to
stdout on connect; both would break the one-line contract of our error and progress output.
"""

from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def silenced_fds(*fds: int):
    """Redirect OS-level file descriptors to /dev/null for the duration of the block."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(fd) for fd in fds]
    try:
        with open(os.devnull, "w") as null:
            for fd in fds:
                os.dup2(null.fileno(), fd)
            yield
    finally:
        for fd, s in zip(fds, saved):
            os.dup2(s, fd)
            os.close(s)


with silenced_fds(1, 2):
    import pybullet  # noqa: E402
    import pybullet_data  # noqa: E402,F401
    from pybullet_utils.bullet_client import BulletClient as _BulletClient  # noqa: E402


def bullet_client(connection_mode=None):
    """A DIRECT (headless) BulletClient, connected silently."""
    with silenced_fds(1):
        return _BulletClient(connection_mode=pybullet.DIRECT if connection_mode is None else connection_mode)

"""User-facing errors.

Every error a user can cause by bad input derives from :class:`OdgError`; the entry points
(``run.py``, ``runners/*``) print its message as one line on stderr and exit non-zero instead of
showing a traceback (set ``HYDRA_FULL_ERROR=1`` or ``ODG_DEBUG=1`` for the traceback).
"""


class OdgError(Exception):
    """Base class of all errors caused by user input (config, layout, checkpoint, data)."""


class LayoutError(OdgError):
    """A layout YAML is malformed (missing field, wrong type, bad value)."""


class PlanningError(OdgError):
    """Start or goal is invalid, or the goal is unreachable on the map."""


class CheckpointError(OdgError):
    """A policy checkpoint is missing, corrupt, or does not match the architecture."""


class DepthError(OdgError):
    """A depth frame carries no usable pixel."""

"""The exceptions the library raises, and the exit codes the CLI maps them to.

The library never prints or exits: it raises one of these with a one-line message that says what went
wrong, the value that was wrong, and what to do next. ``cli`` turns them into exit codes in one place.
"""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    OK = 0
    ERROR = 1  # a bug or an unexpected failure: run again with --traceback and report it
    REFUSED = 2  # bad input, or a result that failed a check: nothing was written
    DEVICE = 3  # camera or robot fault


class TimberWcsError(Exception):
    """Base class of every error the library raises on purpose."""

    exit_code = ExitCode.REFUSED


class ConfigError(TimberWcsError):
    """A settings file or a command-line override is wrong (unknown key, wrong type, out of range)."""


class InputError(TimberWcsError):
    """An input file is missing, corrupt, in the wrong units or otherwise unusable."""


class FitError(TimberWcsError):
    """The scan does not give a trustworthy WCS (face missing, not square, too few points, ...)."""


class CalibrationError(TimberWcsError):
    """A camera-to-robot calibration is missing, broken or not good enough."""


class DeviceError(TimberWcsError):
    """A camera or robot is not reachable, timed out or stopped."""

    exit_code = ExitCode.DEVICE

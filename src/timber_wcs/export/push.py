"""``wcs push``: write a measured BASE into ``BASE_DATA[N]`` on a running controller, with safety rules.

Rules (each tested): only a base index listed in the robot config (``allowed_base_indices``) may be written;
never ``$BASE`` itself; a result whose verdict is not ok is refused; the old value is read and logged first;
the new value is read back and compared within a tolerance; sockets time out.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..capture.c3bridge import C3BridgeClient
from ..errors import ConfigError, DeviceError, FitError
from .krl import check_base_index, frame_literal
from .params import MeasuredBase

_NUM = r"(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)"
_FRAME = re.compile(r"X\s*" + _NUM + r"\s*,\s*Y\s*" + _NUM + r"\s*,\s*Z\s*" + _NUM + r"\s*,\s*A\s*" + _NUM
                    + r"\s*,\s*B\s*" + _NUM + r"\s*,\s*C\s*" + _NUM)


def parse_frame(text: str) -> tuple[float, ...]:
    """X Y Z A B C from a KRL FRAME value such as ``{FRAME: X 1.0,Y 2.0,Z 3.0,A 0.0,B 0.0,C 0.0}``."""
    m = _FRAME.search(text)
    if not m:
        raise DeviceError(f"controller returned something that is not a FRAME: {text[:80]!r}")
    return tuple(float(v) for v in m.groups())


_WRITABLE = re.compile(r"^BASE_DATA\[(\d{1,2})\]$")


def writable_variable(name: str, allowed: list[int]) -> str:
    """The one kind of variable ``wcs push`` may write: ``BASE_DATA[n]`` with n allowed — never ``$BASE``."""
    m = _WRITABLE.match(name.strip())
    if not m:
        raise ConfigError(f"refusing to write {name!r}: only BASE_DATA[n] may be written (never $BASE)")
    if int(m.group(1)) not in allowed:
        raise ConfigError(f"refusing to write {name}: index not in allowed_base_indices {allowed}")
    return name.strip()


@dataclass(frozen=True)
class PushReport:
    variable: str
    old: tuple[float, ...] | None
    new: tuple[float, ...]
    read_back: tuple[float, ...]


def push_base(base: MeasuredBase, host: str, base_index: int, allowed: list[int], port: int = 7000,
              timeout_s: float = 3.0, tol_mm: float = 0.005, tol_deg: float = 0.001, log=print) -> PushReport:
    """Write ``BASE_DATA[base_index]`` and verify it; raises before writing anything unsafe."""
    check_base_index(base_index)
    if base_index not in allowed:
        raise ConfigError(f"base index {base_index} is not in allowed_base_indices {allowed} of the robot config "
                          "— only a base configured for measured beams may be overwritten")
    if not base.ok:
        raise FitError(f"the result's verdict is {base.verdict!r}, not 'ok' — not sending it to the robot")
    var = writable_variable(f"BASE_DATA[{base_index}]", allowed)
    value = frame_literal(base.xyzabc)
    with C3BridgeClient(host, port, timeout_s) as kvp:
        old_text = kvp.read(var)
        old = parse_frame(old_text) if old_text.strip() else None
        log(f"{var} before: {old_text.strip()}")
        kvp.write(var, value)
        back = parse_frame(kvp.read(var))
    new = tuple(float(v) for v in base.xyzabc)
    d_mm = max(abs(a - b) for a, b in zip(back[:3], new[:3], strict=True))
    d_deg = max(abs((a - b + 180.0) % 360.0 - 180.0) for a, b in zip(back[3:], new[3:], strict=True))
    if d_mm > tol_mm or d_deg > tol_deg:
        raise DeviceError(f"{var} read back as {back}, differs from what was written by {d_mm:.4f} mm / "
                          f"{d_deg:.5f}° — check the controller before running the program")
    log(f"{var} after:  {value} (read back, within {tol_mm} mm / {tol_deg}°)")
    return PushReport(var, old, new, back)

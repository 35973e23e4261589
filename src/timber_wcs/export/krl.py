"""KUKA KRL text for a measured BASE (KSS 8 syntax): ``$config.dat`` lines and a ``.dat`` FRAME declaration.

``BASE_DATA[5]={X 1234.500,Y -56.700,Z 901.200,A 12.3000,B -0.8000,C 179.5000}`` and
``BASE_NAME[5,]="BEAM_WCS"``: no spaces after commas, fixed decimals (mm 3, degrees 4).
"""

from __future__ import annotations

import re

from ..errors import ConfigError

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,23}$")
MAX_BASE_INDEX = 32


def check_base_index(index: int) -> int:
    if isinstance(index, bool) or not isinstance(index, int) or not 1 <= index <= MAX_BASE_INDEX:
        raise ConfigError(f"base index must be an integer 1-{MAX_BASE_INDEX}, got {index!r}")
    return index


def check_name(name: str) -> str:
    if not _NAME.match(name):
        raise ConfigError(f"KRL name {name!r}: use 1-24 letters, digits or _, not starting with a digit")
    return name


def frame_literal(xyzabc: tuple[float, ...] | list[float]) -> str:
    """``{X 1234.500,Y -56.700,Z 901.200,A 12.3000,B -0.8000,C 179.5000}``."""
    v = [float(t) for t in xyzabc]
    mm = [round(t, 3) + 0.0 for t in v[:3]]  # + 0.0 turns a rounded -0.0 into 0.0
    deg = [round(t, 4) + 0.0 for t in v[3:]]
    return (f"{{X {mm[0]:.3f},Y {mm[1]:.3f},Z {mm[2]:.3f},"
            f"A {deg[0]:.4f},B {deg[1]:.4f},C {deg[2]:.4f}}}")


def config_dat_lines(xyzabc, index: int, name: str) -> str:
    """The two ``$config.dat`` lines for BASE_DATA[index] and BASE_NAME[index,]."""
    check_base_index(index)
    check_name(name)
    return f'BASE_DATA[{index}]={frame_literal(xyzabc)}\nBASE_NAME[{index},]="{name}"\n'


def dat_declaration(xyzabc, name: str) -> str:
    """A FRAME declaration for a program's ``.dat`` file."""
    check_name(name)
    return f"DECL FRAME {name}={frame_literal(xyzabc)}\n"

"""YAML files: safe loading with validation helpers that name the wrong key, and atomic writing."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..errors import InputError


def load_yaml(path: str | Path, what: str = "YAML file") -> dict[str, Any]:
    """Read a YAML mapping with ``yaml.safe_load``; InputError when missing, unparsable or not a mapping."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{what} not found: {p}") from None
    except OSError as exc:
        raise InputError(f"{what} {p}: cannot read ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise InputError(f"{what} {p}: not valid YAML{where}") from None
    if not isinstance(data, dict):
        raise InputError(f"{what} {p}: expected a mapping of keys, got {type(data).__name__}")
    return data


def _plain(obj: Any) -> Any:
    """Convert numpy scalars/arrays and tuples to plain YAML-safe Python objects."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    return obj


def dump_yaml(data: Mapping[str, Any], header: str = "") -> str:
    """YAML text of ``data`` (key order kept), optionally after a ``#`` comment header."""
    body = yaml.safe_dump(_plain(data), sort_keys=False, default_flow_style=None, width=120)
    lines = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    return lines + body


def write_text_atomic(path: str | Path, text: str | bytes) -> Path:
    """Write a file via a temp file in the same folder + rename: readers never see half a file."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(text, bytes) else "w"
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


def write_yaml_atomic(path: str | Path, data: Mapping[str, Any], header: str = "") -> Path:
    """Atomically write ``data`` as YAML (see write_text_atomic)."""
    return write_text_atomic(path, dump_yaml(data, header))


# --- validation helpers: each names the key that is wrong ---------------------------------------------


def require(data: Mapping[str, Any], key: str, source: str) -> Any:
    if key not in data:
        raise InputError(f"{source}: missing key '{key}'")
    return data[key]


def as_float(value: Any, key: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{source}: '{key}' must be a number, got {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise InputError(f"{source}: '{key}' must be finite, got {value!r}")
    return v


def as_matrix(value: Any, key: str, source: str, shape: tuple[int, ...] = (4, 4)) -> np.ndarray:
    try:
        M = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{source}: '{key}' must be a {shape[0]}x{shape[1]} list of numbers") from None
    if M.shape != shape:
        raise InputError(f"{source}: '{key}' must have shape {shape}, got {M.shape}")
    return M

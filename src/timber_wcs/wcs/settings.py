"""Solver settings: one frozen dataclass, defaults identical to ``config/wcs.yaml`` (a test keeps them equal)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from ..errors import ConfigError


@dataclass(frozen=True)
class SolverSettings:
    """Every length in mm, every angle in degrees."""

    # --- where to look
    crop_length_mm: float = 200.0  # length of beam kept behind the end face, along the beam's own axis
    max_section_mm: float = 400.0  # largest section side a face may span
    up_hint_world: tuple[float, float, float] = (0.0, 0.0, 1.0)  # roughly the top face's outward normal
    max_top_tilt_deg: float = 45.0  # top face normal within this angle of up_hint_world
    beam_axis_hint_world: tuple[float, float, float] | None = None  # from the end into the material, optional
    # --- face detection on a coarse grid
    coarse_pitch_mm: float = 2.0  # sample spacing used to find the faces
    normal_tolerance_deg: float = 15.0  # neighbouring normals closer than this belong to one face
    min_segment_points: int = 150  # smallest coarse segment considered a face candidate
    detect_orthogonality_deg: float = 10.0  # how far from 90° candidate faces may be during detection
    max_edge_gap_mm: float = 10.0  # a face must come this close to its edges with the other two faces
    # --- final fit at full resolution
    edge_margin_mm: float = 5.0  # points this close to a neighbouring face (rounded arris) are not used
    fit_band_mm: float = 3.0  # candidate points for a face lie this close to its coarse plane
    ransac_threshold_mm: float = 1.0  # inlier distance of the RANSAC plane fit
    ransac_iterations: int = 256
    min_face_points: int = 1000  # inliers each face needs at full resolution
    # --- section
    section_corner_trim: float = 0.15  # share of each section edge ignored at either end (rounded corners)
    # --- checks that refuse a result
    max_squareness_deviation_deg: float = 3.0  # |angle between two faces - 90°|
    max_plane_rms_mm: float = 0.8
    max_origin_sigma_mm: float = 0.3  # 1-sigma
    max_axis_sigma_deg: float = 0.1  # 1-sigma
    min_section_mm: float = 20.0
    bootstrap_samples: int = 200
    seed: int = 0

    def replace(self, **changes: Any) -> SolverSettings:
        return dataclasses.replace(self, **changes)


def _coerce(name: str, value: Any, default: Any, source: str) -> Any:
    if default is None or isinstance(default, tuple):
        if value is None:
            if default is not None:
                raise ConfigError(f"{source}: '{name}' may not be null")
            return None
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise ConfigError(f"{source}: '{name}' must be a list of 3 numbers, got {value!r}")
        try:
            return tuple(float(v) for v in value)
        except (TypeError, ValueError):
            raise ConfigError(f"{source}: '{name}' must be a list of 3 numbers, got {value!r}") from None
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{source}: '{name}' must be true or false, got {value!r}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{source}: '{name}' must be an integer, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{source}: '{name}' must be a number, got {value!r}")
    if value < 0:
        raise ConfigError(f"{source}: '{name}' must not be negative, got {value!r}")
    return float(value)


def settings_from_mapping(data: dict[str, Any], source: str, base: SolverSettings | None = None) -> SolverSettings:
    """Settings from a mapping; unknown keys and wrong types are a ConfigError naming the key."""
    base = base or SolverSettings()
    known = {f.name: getattr(base, f.name) for f in fields(SolverSettings)}
    changes = {}
    for key, value in data.items():
        if key not in known:
            raise ConfigError(f"{source}: unknown setting '{key}' (known: {', '.join(sorted(known))})")
        default = SolverSettings.__dataclass_fields__[key].default
        changes[key] = _coerce(key, value, default, source)
    return dataclasses.replace(base, **changes)


def load_settings(path: str | Path | None = None, overrides: list[str] | None = None) -> SolverSettings:
    """Defaults, then the YAML file (its ``solver:`` section or the whole file), then ``key=value`` overrides."""
    settings = SolverSettings()
    if path is not None:
        p = Path(path)
        try:
            data = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
        except FileNotFoundError:
            raise ConfigError(f"settings file not found: {p}") from None
        except yaml.YAMLError:
            raise ConfigError(f"settings file {p}: not valid YAML") from None
        if not isinstance(data, dict):
            raise ConfigError(f"settings file {p}: expected a mapping")
        data = data.get("solver", data)
        settings = settings_from_mapping(data, str(p), settings)
    for item in overrides or []:
        key, sep, text = item.partition("=")
        if not sep:
            raise ConfigError(f"--set expects key=value, got {item!r}")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            raise ConfigError(f"--set {key}: cannot parse value {text!r}") from None
        settings = settings_from_mapping({key.strip(): value}, "--set", settings)
    return settings

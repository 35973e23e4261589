"""Calibration boards (config/calibration.yaml): checkerboard and ChArUco, corner model in the board frame.

Board frame: origin at the first inner corner, x along the columns, y along the rows, z out of the
printed face (right-handed), mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError


@dataclass(frozen=True)
class BoardSpec:
    kind: str  # "checkerboard" or "charuco"
    cols: int  # inner corners along x (checkerboard) / squares along x (charuco)
    rows: int  # inner corners along y (checkerboard) / squares along y (charuco)
    square_mm: float
    marker_mm: float = 0.0  # charuco only
    dictionary: str = "DICT_5X5_100"  # charuco only

    @property
    def inner(self) -> tuple[int, int]:
        """Inner corners (cols, rows)."""
        return (self.cols, self.rows) if self.kind == "checkerboard" else (self.cols - 1, self.rows - 1)

    def corner_model(self) -> np.ndarray:
        """(N, 3) inner corner positions in the board frame, mm, OpenCV's order (row by row)."""
        c, r = self.inner
        jj, ii = np.meshgrid(np.arange(c), np.arange(r))
        return np.column_stack([jj.ravel() * self.square_mm, ii.ravel() * self.square_mm, np.zeros(c * r)])

    def to_dict(self) -> dict:
        d = {"kind": self.kind, "cols": self.cols, "rows": self.rows, "square_mm": self.square_mm}
        if self.kind == "charuco":
            d |= {"marker_mm": self.marker_mm, "dictionary": self.dictionary}
        return d


def board_from_dict(d: dict, source: str = "board") -> BoardSpec:
    try:
        kind = str(d["kind"])
        spec = BoardSpec(kind, int(d["cols"]), int(d["rows"]), float(d["square_mm"]),
                         float(d.get("marker_mm", 0.0)), str(d.get("dictionary", "DICT_5X5_100")))
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{source}: board needs kind, cols, rows, square_mm ({exc})") from None
    if kind not in ("checkerboard", "charuco"):
        raise ConfigError(f"{source}: board kind must be checkerboard or charuco, got {kind!r}")
    if spec.cols < 3 or spec.rows < 3 or not 1.0 <= spec.square_mm <= 500.0:
        raise ConfigError(f"{source}: board of {spec.cols}x{spec.rows}, {spec.square_mm} mm squares is implausible")
    if kind == "charuco" and not 0 < spec.marker_mm < spec.square_mm:
        raise ConfigError(f"{source}: charuco marker_mm must be between 0 and square_mm")
    return spec

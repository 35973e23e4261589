"""Export a measured BASE as KRL, YAML, JSON or a COMPAS Frame (``wcs export``)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..io.yamlio import dump_yaml
from .krl import config_dat_lines, dat_declaration
from .params import MeasuredBase

FORMATS = ("krl", "yaml", "json", "compas")
DATUM = ("timber-wcs datum: origin at the corner of the end, top and camera-side faces (plane intersection); "
         "x along the top/side edge into the material, z out of the top face, y = z x x")


def base_dict(base: MeasuredBase) -> dict[str, Any]:
    X, Y, Z, A, B, C = base.xyzabc
    return {
        "base": {"X": X, "Y": Y, "Z": Z, "A": A, "B": B, "C": C},
        "section": {"Width": base.width_mm, "Height": base.height_mm,
                    "y_range_mm": base.section_y_range_mm, "z_range_mm": base.section_z_range_mm},
        "units": {"length": "mm", "angle": "deg", "angles": "R = Rz(A) Ry(B) Rx(C)"},
        "datum": DATUM,
        "quality": base.quality,
        "provenance": base.provenance,
    }


def compas_frames(base: MeasuredBase) -> dict[str, Any]:
    """COMPAS Frame data of the WCS corner and of compas_timber's centreline start frame.

    compas_timber's ``Beam(frame, length, width, height)`` puts its frame on the centreline at the start of
    the beam (x along it, y across the width, z along the height), not on our corner: the centreline frame
    is the WCS moved to the section centre (y, z of the section centre, in the end plane).
    """
    M = base.world_T_wcs
    R, o = M[:3, :3], M[:3, 3]
    yc = float(np.mean(base.section_y_range_mm)) if base.section_y_range_mm else base.width_mm / 2
    zc = float(np.mean(base.section_z_range_mm)) if base.section_z_range_mm else -base.height_mm / 2
    centre = o + R @ np.array([0.0, yc, zc])

    def frame(point: np.ndarray) -> dict[str, Any]:
        return {"dtype": "compas.geometry/Frame",
                "data": {"point": [float(v) for v in point], "xaxis": [float(v) for v in R[:, 0]],
                         "yaxis": [float(v) for v in R[:, 1]]}}

    return {"wcs_frame": frame(o), "centreline_frame": frame(centre),
            "centreline_offset_in_wcs_mm": [0.0, yc, zc], "width_mm": base.width_mm,
            "height_mm": base.height_mm, "datum": DATUM}


def export_text(base: MeasuredBase, fmt: str, base_index: int = 1, name: str = "BEAM_WCS") -> str:
    if fmt == "krl":
        return (f"; timber-wcs BASE, mm and degrees (R = Rz(A) Ry(B) Rx(C)); {DATUM}\n"
                f"; $config.dat:\n{config_dat_lines(base.xyzabc, base_index, name)}"
                f"; program .dat:\n{dat_declaration(base.xyzabc, name)}")
    if fmt == "yaml":
        return dump_yaml(base_dict(base), "timber-wcs measured BASE")
    if fmt == "json":
        return json.dumps(base_dict(base), indent=2) + "\n"
    if fmt == "compas":
        data = compas_frames(base)
        try:  # with compas installed, let it check the data round-trips as a real Frame
            from compas.geometry import Frame

            Frame.__from_data__(data["wcs_frame"]["data"])
        except ImportError:
            pass
        return json.dumps(data, indent=2) + "\n"
    raise ConfigError(f"unknown export format {fmt!r} (use one of {', '.join(FORMATS)})")

"""``wcs demo``: three simulated pieces of different real sections, measured, against the truth."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..errors import ExitCode, TimberWcsError
from ..io.yamlio import load_yaml
from ..pipeline import compute_files
from ..wcs.settings import SolverSettings
from .main import print_json
from .simulate import simulate_to_files

PIECES = (("piece-1", (88.4, 91.2), 11), ("piece-2", (90.0, 90.0), 12), ("piece-3", (91.6, 88.9), 13))


def run_demo(args: argparse.Namespace) -> ExitCode:
    rows = []
    print("timber-wcs demo: three simulated beam ends (Zivid 2 M70, 1944x1200), measured from scratch", file=sys.stderr)
    for name, section, seed in PIECES:
        folder = args.out / name
        files = simulate_to_files(folder / "capture", seed, section, exact=True)
        truth = load_yaml(files["truth"])
        try:
            run = compute_files(files["cloud"], files["capture_info"], folder, SolverSettings())
        except TimberWcsError as exc:
            rows.append({"piece": name, "error": str(exc)})
            continue
        r = run.result
        T = np.asarray(truth["world_T_wcs"])
        d_origin = float(np.linalg.norm(r.world_T_wcs[:3, 3] - T[:3, 3]))
        ang = [float(np.degrees(np.arccos(np.clip(r.world_T_wcs[:3, i] @ T[:3, i], -1, 1)))) for i in range(3)]
        rows.append({"piece": name, "measured": [round(v, 3) for v in r.xyzabc],
                     "true": [round(v, 3) for v in truth["xyzabc"]],
                     "width": [r.width_mm, truth["Width"]], "height": [r.height_mm, truth["Height"]],
                     "origin_error_mm": d_origin, "axis_error_deg": max(ang), "seconds": sum(r.timings_s.values())})
    if args.json:
        print_json(rows)
        return ExitCode.OK
    print()
    print(f"{'piece':<8} {'':<9}{'X mm':>10}{'Y mm':>10}{'Z mm':>10}{'A°':>9}{'B°':>9}{'C°':>9}"
          f"{'Width':>9}{'Height':>9}")
    for row in rows:
        if "error" in row:
            print(f"{row['piece']:<8} REFUSED: {row['error']}")
            continue
        for label, xyzabc, w, h in (("measured", row["measured"], row["width"][0], row["height"][0]),
                                    ("true", row["true"], row["width"][1], row["height"][1])):
            x, y, z, a, b, c = xyzabc
            print(f"{row['piece'] if label == 'measured' else '':<8} {label:<9}{x:10.2f}{y:10.2f}{z:10.2f}"
                  f"{a:9.3f}{b:9.3f}{c:9.3f}{w:9.2f}{h:9.2f}")
        print(f"{'':<8} {'error':<9}  origin {row['origin_error_mm']:.3f} mm, axes {row['axis_error_deg']:.4f}°, "
              f"Width {row['width'][0] - row['width'][1]:+.2f} mm, Height {row['height'][0] - row['height'][1]:+.2f} mm"
              f"  ({row['seconds']:.1f} s)")
    print(f"\nResults (output_parameters.yaml, cropped_cloud.ply, wcs.png) are in {args.out}/<piece>/")
    return ExitCode.OK

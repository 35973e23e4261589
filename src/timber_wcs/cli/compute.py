"""``wcs compute``."""

from __future__ import annotations

import argparse
import sys

from ..errors import ExitCode
from ..pipeline import compute_files
from ..wcs.settings import load_settings
from .main import print_json


def summary_lines(run, cloud_name: str) -> list[str]:
    r = run.result
    q = r.quality
    X, Y, Z, A, B, C = r.xyzabc
    t = r.timings_s
    sig = q["sigma"]
    shape = "x".join(str(v) for v in run.cloud_shape)
    lines = [
        f"timber-wcs compute — {cloud_name} ({shape}, {q['points']['valid'] / 1e6:.2f} M valid points)",
        f"  BASE     X {X:10.3f}  Y {Y:10.3f}  Z {Z:10.3f} mm   A {A:9.4f}  B {B:9.4f}  C {C:9.4f} deg",
        f"  Section  Width {r.width_mm:7.2f} mm  Height {r.height_mm:7.2f} mm   "
        f"(1σ ±{sig['width_mm']:.2f} / ±{sig['height_mm']:.2f} mm)",
        "  Face       inliers   RMS mm",
    ]
    for k in ("end", "side", "top"):
        lines.append(f"   {k:<6} {q['planes'][k]['inliers']:>10}   {q['planes'][k]['rms_mm']:6.3f}")
    sq = q["squareness"]
    lines.append(f"  Squareness  end/side {sq['end_side_deg']:.2f}°  end/top {sq['end_top_deg']:.2f}°  "
                 f"side/top {sq['side_top_deg']:.2f}°")
    lines.append(f"  1σ         origin {sig['origin_mm']:.3f} mm  x axis {sig['x_axis_deg']:.4f}°  "
                 f"z axis {sig['z_axis_deg']:.4f}°")
    lines.append("  Time       " + "  ".join(f"{k} {v:.2f} s" for k, v in t.items()))
    return lines


def run_compute(args: argparse.Namespace) -> ExitCode:
    settings = load_settings(args.config, args.overrides)
    run = compute_files(args.cloud, args.capture_info, args.out, settings, args.cloud_unit, png=not args.no_png)
    if args.json:
        print_json({k: run.output[k] for k in ("X", "Y", "Z", "A", "B", "C", "Width", "Height")}
                   | {"quality": run.output["quality"], "files": {k: str(v) for k, v in run.files.items()},
                      "timings_s": run.output["provenance"]["timings_s"]})
    else:
        print("\n".join(summary_lines(run, args.cloud.name)))
        names = ", ".join(p.name for p in run.files.values())
        print(f"  OK — all checks passed; wrote {names} in {args.out}")
    if args.show:
        _show(run)
    return ExitCode.OK


def _show(run) -> None:
    import os

    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        print("--show: no display here; look at wcs.png instead", file=sys.stderr)
        return
    import numpy as np
    import open3d as o3d

    from ..viz.render import FACE_BGR

    r = run.result
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(r.cropped_world.astype(np.float64)))
    colours = np.array([FACE_BGR[int(k)][::-1] for k in r.cropped_face], float) / 255
    pcd.colors = o3d.utility.Vector3dVector(colours)
    frame = o3d.geometry.TriangleMesh.create_coordinate_frame(size=60.0)
    frame.transform(r.world_T_wcs)
    o3d.visualization.draw_geometries([pcd, frame], window_name="timber-wcs: WCS (x red, y green, z blue)")

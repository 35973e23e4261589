"""Accuracy of ``wcs compute`` on many simulated full-resolution scans with every nuisance switched on.

    python benchmarks/accuracy.py --scans 100 [--seed0 1000] [--json out.json]

Prints success rate, silent failures (exit 0 with origin > 1 mm, an axis > 0.5° or a section side > 1 mm
off), error percentiles, and the study's "mode of the extreme coordinates" section on the same scans.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter

import numpy as np

from timber_wcs.errors import TimberWcsError
from timber_wcs.sim import simulate_scan
from timber_wcs.transforms import invert, transform_points
from timber_wcs.wcs.section import study_section
from timber_wcs.wcs.settings import SolverSettings
from timber_wcs.wcs.solver import compute_wcs


def axis_err_deg(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(a @ b, -1, 1))))


def run(n: int, seed0: int, settings: SolverSettings) -> list[dict]:
    rows = []
    for i in range(n):
        seed = seed0 + i
        scan = simulate_scan(seed)
        t = scan.truth
        t0 = time.perf_counter()
        try:
            r = compute_wcs(scan.cloud, scan.world_T_camera, settings)
        except TimberWcsError as exc:
            rows.append({"seed": seed, "ok": False, "reason": str(exc).split(" — ")[0][:90]})
            print(f"{seed}: refused: {exc}", flush=True)
            continue
        dt = time.perf_counter() - t0
        T, M = t.world_T_wcs, r.world_T_wcs
        q = transform_points(invert(M), r.cropped_world[r.cropped_face == 0].astype(float))
        sw, sh = study_section(q)
        row = {
            "seed": seed, "ok": True, "seconds": dt,
            "origin_mm": float(np.linalg.norm(M[:3, 3] - T[:3, 3])),
            "x_deg": axis_err_deg(M[:3, 0], T[:3, 0]), "y_deg": axis_err_deg(M[:3, 1], T[:3, 1]),
            "z_deg": axis_err_deg(M[:3, 2], T[:3, 2]),
            "width_err": r.width_mm - t.section.width_mm, "height_err": r.height_mm - t.section.height_mm,
            "study_width_err": sw - t.section.width_mm, "study_height_err": sh - t.section.height_mm,
            "sigma_origin": r.quality["sigma"]["origin_mm"],
        }
        row["silent"] = bool(row["origin_mm"] > 1 or max(row["x_deg"], row["y_deg"], row["z_deg"]) > 0.5
                             or abs(row["width_err"]) > 1 or abs(row["height_err"]) > 1)
        rows.append(row)
        print(f"{seed}: origin {row['origin_mm']:.3f} mm  x {row['x_deg']:.3f}°  z {row['z_deg']:.3f}°  "
              f"W {row['width_err']:+.3f}  H {row['height_err']:+.3f}  (study W {row['study_width_err']:+.2f} "
              f"H {row['study_height_err']:+.2f})  {dt:.2f} s" + ("  SILENT FAILURE" if row["silent"] else ""),
              flush=True)
    return rows


def report(rows: list[dict]) -> str:
    ok = [r for r in rows if r["ok"]]
    n = len(rows)
    out = [f"scans: {n}   success: {len(ok)}/{n} = {100 * len(ok) / n:.1f} %   "
           f"silent failures: {sum(r['silent'] for r in ok)}"]
    if not ok:
        return "\n".join(out)

    def pct(key, absval=True):
        v = np.array([abs(r[key]) if absval else r[key] for r in ok])
        return f"median {np.median(v):.3f}  p95 {np.percentile(v, 95):.3f}  max {v.max():.3f}"

    out += [
        f"origin error mm       {pct('origin_mm')}",
        f"x axis error deg      {pct('x_deg')}",
        f"z axis error deg      {pct('z_deg')}",
        f"Width |error| mm      {pct('width_err')}   (signed median {np.median([r['width_err'] for r in ok]):+.3f})",
        f"Height |error| mm     {pct('height_err')}   (signed median {np.median([r['height_err'] for r in ok]):+.3f})",
        f"study Width |err| mm  {pct('study_width_err')}",
        f"study Height |err| mm {pct('study_height_err')}",
        f"solve time s          {pct('seconds')}",
    ]
    reasons = Counter(r["reason"] for r in rows if not r["ok"])
    for k, v in reasons.most_common():
        out.append(f"refused x{v}: {k}")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scans", type=int, default=100)
    ap.add_argument("--seed0", type=int, default=1000)
    ap.add_argument("--json")
    a = ap.parse_args()
    rows = run(a.scans, a.seed0, SolverSettings())
    print()
    print(report(rows))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()

"""Speed of ``wcs compute`` on full 1944 x 1200 scans against the study's plain-Open3D construction.

    python benchmarks/bench_compute.py [--runs 5]

Both run in this process on the same scans (read / crop / fit / section, median of the runs), then both
as whole processes (`wcs compute` vs `python benchmarks/study_open3d.py`), since start-up and imports
are part of what an operator waits for. Prints ratios against the baseline.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from study_open3d import study_wcs  # noqa: E402
from timber_wcs.cli.simulate import simulate_to_files  # noqa: E402
from timber_wcs.io.capture_info import read_capture_info  # noqa: E402
from timber_wcs.io.clouds import read_cloud  # noqa: E402
from timber_wcs.wcs.solver import compute_wcs  # noqa: E402


def median_steps(samples: list[dict]) -> dict:
    return {k: statistics.median(s[k] for s in samples) for k in samples[0]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 4])
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="wcs-bench-"))
    ours, base = [], []
    wall_ours, wall_base = [], []
    for seed in a.seeds:
        files = simulate_to_files(tmp / f"s{seed}", seed, (90.0, 90.0), fmt="ply", clutter=False)
        cloud_p, info_p = str(files["cloud"]), str(files["capture_info"])
        for _ in range(a.runs):
            t0 = time.perf_counter()
            info = read_capture_info(info_p)
            cloud = read_cloud(cloud_p)
            t_read = time.perf_counter() - t0
            r = compute_wcs(cloud, info.world_T_camera)
            ours.append({"read": t_read, **r.timings_s, "solve": sum(r.timings_s.values())})
            b = study_wcs(cloud_p, info_p)
            base.append({**b["timings_s"], "solve": sum(v for k, v in b["timings_s"].items() if k != "read")})
            t0 = time.perf_counter()
            subprocess.run([str(Path(sys.executable).parent / "wcs"), "compute", "--cloud", cloud_p,
                            "--capture-info", info_p, "--out", str(tmp / "out")], check=True, capture_output=True)
            wall_ours.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, str(HERE / "study_open3d.py"), cloud_p, info_p], check=True,
                           capture_output=True)
            wall_base.append(time.perf_counter() - t0)
    mo, mb = median_steps(ours), median_steps(base)
    print(f"full-resolution scans (1944 x 1200 PLY), seeds {a.seeds}, {a.runs} runs each — median seconds")
    print(f"{'step':<10}{'timber-wcs':>12}{'study/Open3D':>14}{'ratio':>8}")
    for k in ("read", "crop", "fit", "section", "solve"):
        print(f"{k:<10}{mo[k]:12.3f}{mb[k]:14.3f}{mo[k] / mb[k]:8.2f}")
    wo, wb = statistics.median(wall_ours), statistics.median(wall_base)
    print(f"{'process':<10}{wo:12.3f}{wb:14.3f}{wo / wb:8.2f}   (whole `wcs compute` incl. writing PLY + PNG)")
    print("timber-wcs 'crop' includes finding the faces; 'solve' = crop + fit + section (read excluded)")


if __name__ == "__main__":
    main()

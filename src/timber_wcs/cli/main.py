"""``wcs`` command line: a thin layer over the library. Exit codes: 0 ok, 1 bug, 2 refused/bad input,
3 device fault. Results go to files and stdout (``--json``); diagnostics to stderr."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from .. import __version__
from ..errors import ExitCode, TimberWcsError


def _add_solver_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", type=Path, help="solver settings YAML (default: built-in = config/wcs.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one setting, e.g. --set crop_length_mm=250 (repeatable)")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="wcs", description="Measure a timber piece's KUKA BASE and section.")
    p.add_argument("--version", action="version", version=f"timber-wcs {__version__}")
    p.add_argument("--traceback", action="store_true", help="show the full traceback on errors")
    sub = p.add_subparsers(dest="command", required=True)

    c = sub.add_parser("compute", help="one scan + pose_capture_info.yaml -> output_parameters.yaml")
    c.add_argument("--cloud", type=Path, required=True, help="organized cloud (.ply, .npz, .zdf), camera frame")
    c.add_argument("--capture-info", type=Path, required=True, help="pose_capture_info.yaml")
    c.add_argument("--out", type=Path, required=True, help="output folder")
    c.add_argument("--cloud-unit", choices=("mm", "m"), default="mm", help="unit stored in the cloud file")
    c.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    c.add_argument("--no-png", action="store_true", help="skip the wcs.png picture")
    c.add_argument("--show", action="store_true", help="open an interactive 3D view (needs a display)")
    _add_solver_options(c)

    s = sub.add_parser("simulate", help="write a synthetic scan with ground truth (truth.yaml)")
    s.add_argument("--out", type=Path, required=True)
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--section", default="90x90", help="nominal section WxH in mm, e.g. 90x90")
    s.add_argument("--exact-section", action="store_true", help="use the section as given (no sawing tolerance)")
    s.add_argument("--format", choices=("npz", "ply"), default="npz")
    s.add_argument("--decimate", type=int, default=1, help="render with N x fewer pixels per axis")
    s.add_argument("--no-clutter", action="store_true", help="no table, clamps or floor")

    e = sub.add_parser("export", help="output_parameters.yaml -> KRL / YAML / JSON / COMPAS frame")
    e.add_argument("--params", type=Path, required=True, help="output_parameters.yaml")
    e.add_argument("--format", choices=("krl", "yaml", "json", "compas"), default="krl")
    e.add_argument("--base-index", type=int, default=1, help="BASE_DATA index for KRL (1-32)")
    e.add_argument("--name", default="BEAM_WCS", help="KRL base / FRAME name")
    e.add_argument("--out", type=Path, help="write to this file instead of stdout")

    pu = sub.add_parser("push", help="write the BASE into BASE_DATA[N] on the controller (KukaVarProxy/C3 Bridge)")
    pu.add_argument("--params", type=Path, required=True, help="output_parameters.yaml")
    pu.add_argument("--base-index", type=int, required=True)
    pu.add_argument("--host", help="controller address (default: controller.host in the robot config)")
    pu.add_argument("--port", type=int, help="default 7000")
    pu.add_argument("--robot-config", type=Path, default=Path("config/robot.yaml"),
                    help="robot config with controller.allowed_base_indices (default config/robot.yaml)")

    ca = sub.add_parser("calibrate", help="camera-to-robot hand-eye calibration -> calibration_results.yaml")
    ca.add_argument("--dataset", type=Path, help="recorded dataset folder (pose_NNN.yaml ...)")
    ca.add_argument("--simulate", action="store_true", help="live run on the built-in simulator (records first)")
    ca.add_argument("--cell", type=Path, help="cell config with calibration_joints_deg (default config/cell.yaml)")
    ca.add_argument("--seed", type=int, default=0)
    ca.add_argument("--mode", choices=("eye-in-hand", "eye-to-hand"))
    ca.add_argument("--config", type=Path, help="calibration settings (default: built-in = config/calibration.yaml)")
    ca.add_argument("--camera-id", help="camera serial number to record in the result")
    ca.add_argument("--out", type=Path, default=Path("calibration_results.yaml"))
    ca.add_argument("--json", action="store_true")

    ve = sub.add_parser("verify-calibration", help="spread of the board position over new stops (mm)")
    ve.add_argument("--calibration", type=Path, required=True)
    ve.add_argument("--dataset", type=Path, required=True)
    ve.add_argument("--config", type=Path)
    ve.add_argument("--json", action="store_true")

    for name, helptext in (("capture", "move to the capture pose, capture, save clouds + pose_capture_info.yaml"),
                           ("measure", "capture + compute one piece into runs/<date>/<piece>/")):
        m = sub.add_parser(name, help=helptext)
        m.add_argument("--calibration", type=Path, default=Path("calibration_results.yaml"))
        m.add_argument("--cell", type=Path, help="cell config (default config/cell.yaml)")
        m.add_argument("--replay", type=Path, help="replay recorded captures from this folder instead of a camera")
        m.add_argument("--seed", type=int, default=0, help="simulator seed (which piece is clamped)")
        if name == "capture":
            m.add_argument("--out", type=Path, required=True)
        else:
            m.add_argument("--piece", help="piece id (default piece-NNN)")
            m.add_argument("--runs", type=Path, default=Path("runs"))
            _add_solver_options(m)

    d = sub.add_parser("demo", help="simulate three pieces and measure them: measured vs true")
    d.add_argument("--out", type=Path, default=Path("demo_out"))
    d.add_argument("--json", action="store_true")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "compute":
            from .compute import run_compute

            return int(run_compute(args))
        if args.command == "simulate":
            from .simulate import run_simulate

            return int(run_simulate(args))
        if args.command == "export":
            from .export import run_export

            return int(run_export(args))
        if args.command == "push":
            from .export import run_push

            return int(run_push(args))
        if args.command == "calibrate":
            from .calibrate import run_calibrate

            return int(run_calibrate(args))
        if args.command == "verify-calibration":
            from .calibrate import run_verify

            return int(run_verify(args))
        if args.command in ("capture", "measure"):
            from .measure import run_capture, run_measure

            return int((run_capture if args.command == "capture" else run_measure)(args))
        if args.command == "demo":
            from .demo import run_demo

            return int(run_demo(args))
        parser.error(f"unknown command {args.command}")
    except TimberWcsError as exc:
        if args.traceback:
            raise
        print(f"wcs {args.command}: error: {exc}", file=sys.stderr)
        return int(exc.exit_code)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: say so in one line, --traceback shows it all
        if args.traceback:
            raise
        print(f"wcs {args.command}: unexpected {type(exc).__name__}: {exc} (run again with --traceback "
              "and report it)", file=sys.stderr)
        return int(ExitCode.ERROR)
    return int(ExitCode.OK)


def print_json(data: object) -> None:
    json.dump(data, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    sys.exit(main())

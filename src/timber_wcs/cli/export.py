"""``wcs export`` and ``wcs push``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import ConfigError, ExitCode
from ..export.formats import export_text
from ..export.params import read_output_parameters
from ..io.yamlio import load_yaml, write_text_atomic


def run_export(args: argparse.Namespace) -> ExitCode:
    base = read_output_parameters(args.params)
    if not base.ok:
        raise ConfigError(f"{args.params}: verdict is {base.verdict!r}, not 'ok' — nothing to export")
    text = export_text(base, args.format, args.base_index, args.name)
    if args.out:
        write_text_atomic(args.out, text)
        print(f"wrote {args.out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return ExitCode.OK


def robot_config(path: Path | None) -> dict:
    if path is None:
        return {}
    data = load_yaml(path, "robot config")
    ctrl = data.get("controller", {})
    if not isinstance(ctrl, dict):
        raise ConfigError(f"{path}: 'controller' must be a mapping")
    allowed = ctrl.get("allowed_base_indices", [])
    if not isinstance(allowed, list) or not all(isinstance(i, int) and not isinstance(i, bool) for i in allowed):
        raise ConfigError(f"{path}: 'controller.allowed_base_indices' must be a list of integers")
    return ctrl


def run_push(args: argparse.Namespace) -> ExitCode:
    from ..export.push import push_base

    ctrl = robot_config(args.robot_config)
    host = args.host or ctrl.get("host")
    if not host:
        raise ConfigError("no controller address: pass --host or set controller.host in the robot config")
    base = read_output_parameters(args.params)
    report = push_base(base, host, args.base_index, list(ctrl.get("allowed_base_indices", [])),
                       port=args.port or int(ctrl.get("port", 7000)), timeout_s=float(ctrl.get("timeout_s", 3.0)),
                       tol_mm=float(ctrl.get("read_back_tolerance_mm", 0.005)),
                       tol_deg=float(ctrl.get("read_back_tolerance_deg", 0.001)),
                       log=lambda m: print(m, file=sys.stderr))
    print(f"OK — {report.variable} written and read back. The program sees it when it assigns $BASE again "
          f"(BAS(#BASE,{args.base_index}) or $BASE=BASE_DATA[{args.base_index}]).")
    return ExitCode.OK

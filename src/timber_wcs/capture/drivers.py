"""Build the robot and camera drivers a cell configuration asks for (simulated, RoboDK, Zivid, replay)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import ConfigError
from .camera import ReplayCamera, SimulatedCamera, ZividCamera
from .cell import SimulatedCell
from .robot import RoboDKRobot, SimulatedRobot


def make_drivers(cell: dict[str, Any], seed: int = 0, robot_fail: str | None = None, camera_fail: str | None = None,
                 replay: Path | None = None):
    """(robot, camera, simulated cell or None) for ``cell`` (config/cell.yaml); faults only for the simulator."""
    sim_cell = None
    kind_r, kind_c = cell.get("robot", "simulated"), "replay" if replay else cell.get("camera", "simulated")
    if kind_r == "simulated":
        robot = SimulatedRobot(seed, fail=robot_fail)
    elif kind_r == "robodk":
        robot = RoboDKRobot(str(cell.get("robodk_robot_name", "")))
    else:
        raise ConfigError(f"cell.robot must be simulated or robodk, got {kind_r!r}")
    if kind_c == "simulated":
        if kind_r != "simulated":
            raise ConfigError("the simulated camera needs the simulated robot (it renders from the robot's pose)")
        sim_cell = SimulatedCell.create(int(cell.get("simulator_seed", 7)))
        camera = SimulatedCamera(sim_cell, robot, seed, fail=camera_fail)
    elif kind_c == "zivid":
        camera = ZividCamera()
    elif kind_c == "replay":
        camera = ReplayCamera(replay or Path(str(cell.get("replay_folder"))))
    else:
        raise ConfigError(f"cell.camera must be simulated, zivid or replay, got {kind_c!r}")
    settings = cell.get("camera_settings")
    camera.apply_settings(Path(settings) if settings else None)
    return robot, camera, sim_cell

"""Robot interface: move to a joint target, read joints and the flange pose, stop.

``SimulatedRobot`` (KR 210 R3100-2 kinematics, repeatability noise, faults on demand for tests) and
``RoboDKRobot`` (the ``robodk`` package, optional extra) share the ``Robot`` protocol.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ..errors import DeviceError
from .kinematics import forward_kinematics, within_limits


class Robot(Protocol):
    def move_joints(self, joints_deg: list[float]) -> None: ...
    def joints(self) -> np.ndarray: ...
    def base_T_flange(self) -> np.ndarray: ...
    def stop(self) -> None: ...


class SimulatedRobot:
    """A KR 210 R3100-2 that reaches its targets (to ``repeatability_mm``) unless told to fail.

    ``fail`` may be "unreachable" (not connected), "stop_mid_move" (stops on the n-th move) or None.
    """

    def __init__(self, rng: np.random.Generator | int | None = 0, repeatability_mm: float = 0.06,
                 fail: str | None = None, fail_on_move: int = 1) -> None:
        self.rng = np.random.default_rng(rng)
        self.repeatability_mm = repeatability_mm
        self.fail, self.fail_on_move = fail, fail_on_move
        self._joints = np.array([0.0, -90.0, 90.0, 0.0, 0.0, 0.0])
        self._moves = 0
        self._offset = np.zeros(3)
        if fail == "unreachable":
            raise DeviceError("robot not reachable (simulated) — check the controller and RoboDK connection")

    def move_joints(self, joints_deg) -> None:
        q = np.asarray(joints_deg, float)
        if q.shape != (6,) or not within_limits(q):
            raise DeviceError(f"joint target {np.round(q, 2).tolist()} is outside the robot's joint limits")
        self._moves += 1
        if self.fail == "stop_mid_move" and self._moves >= self.fail_on_move:
            self._joints = 0.5 * (self._joints + q)
            raise DeviceError(f"robot stopped mid-move (move {self._moves}) — check the safety circuit, then retry")
        self._joints = q
        self._offset = self.rng.normal(0, self.repeatability_mm / np.sqrt(3), 3)

    def joints(self) -> np.ndarray:
        return self._joints.copy()

    def true_base_T_flange(self) -> np.ndarray:
        """Where the flange really is (the reported pose plus the repeatability error)."""
        T = forward_kinematics(self._joints)
        T[:3, 3] += self._offset
        return T

    def base_T_flange(self) -> np.ndarray:
        return forward_kinematics(self._joints)

    def stop(self) -> None:
        pass


class RoboDKRobot:
    """A robot driven through RoboDK (``pip install 'timber-wcs[robodk]'``): MoveJ, Joints(), Pose()."""

    def __init__(self, robot_name: str = "", host: str | None = None) -> None:
        try:
            from robodk import robolink
        except ImportError:
            raise DeviceError("the RoboDK driver needs the robodk package — pip install 'timber-wcs[robodk]' "
                              "and start RoboDK") from None
        try:
            self._rdk = robolink.Robolink(robodk_ip=host) if host else robolink.Robolink()
            self._robot = self._rdk.Item(robot_name, robolink.ITEM_TYPE_ROBOT)
        except Exception as exc:  # robolink raises plain Exceptions when RoboDK is not running
            raise DeviceError(f"cannot connect to RoboDK ({exc})") from None
        if not self._robot.Valid():
            raise DeviceError(f"RoboDK has no robot named {robot_name!r}")

    def move_joints(self, joints_deg) -> None:
        try:
            self._robot.MoveJ(list(map(float, joints_deg)), blocking=True)
        except Exception as exc:
            raise DeviceError(f"RoboDK move failed ({exc})") from None

    def joints(self) -> np.ndarray:
        return np.asarray(self._robot.Joints().list(), float)[:6]

    def base_T_flange(self) -> np.ndarray:
        # Pose() is the flange (tool-free) pose in the robot base frame, mm
        return np.array(self._robot.SolveFK(self._robot.Joints()).rows, float)

    def stop(self) -> None:
        self._robot.Stop()

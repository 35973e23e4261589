"""A simulated robot cell: a KR 210 R3100-2 with a camera on its flange, a calibration board on the table
and a timber piece clamped where the capture pose looks. Deterministic from its seed, so separate
``wcs calibrate --simulate`` and ``wcs measure --simulate`` runs see the same camera mount."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..calibration.boards import BoardSpec
from ..io.clouds import Cloud
from ..sim.board import render_board
from ..sim.scene import CameraModel, SceneSpec, random_scene, render_scan, true_wcs
from ..sim.timber import random_beam
from ..transforms import axis_angle_matrix, invert, make_transform
from .kinematics import forward_kinematics, inverse_kinematics


@dataclass
class SimulatedCell:
    flange_T_camera: np.ndarray  # the real camera mount (what calibration must find)
    base_T_board: np.ndarray
    board: BoardSpec
    camera: CameraModel
    camera_id: str = "SIM-ZIVID2-M70"
    board_camera: CameraModel | None = None  # board captures at half resolution: a quicker simulated calibration
    piece: SceneSpec | None = None  # body frame placed in the base frame: spec.world_T_body
    show: str = "piece"  # "piece" or "board"

    @staticmethod
    def create(seed: int = 7, camera: CameraModel | None = None) -> SimulatedCell:
        rng = np.random.default_rng(seed)
        mount = make_transform(axis_angle_matrix(rng.normal(size=3), rng.uniform(5, 15)),
                               [rng.uniform(60, 120), rng.uniform(-40, 40), rng.uniform(120, 200)])
        board = make_transform(axis_angle_matrix([0, 0, 1], 90) @ axis_angle_matrix([1, 0, 0], 180), [1600, -400, 300])
        cam = camera or CameraModel()
        return SimulatedCell(mount, board, BoardSpec("checkerboard", 9, 6, 30.0), cam, board_camera=cam.decimated(2))

    #: where pieces are clamped (body frame of the beam in the robot base), and the capture view of it
    nominal_world_T_body = make_transform(np.eye(3), [2000.0, 150.0, 600.0])

    def capture_camera_pose(self) -> np.ndarray:
        """``base_T_camera`` the capture pose is designed for: ~700 mm from the beam end, above, in front, beside."""
        from ..transforms import look_at

        az, el = np.radians(35.0), np.radians(40.0)
        view = np.array([-np.cos(el) * np.cos(az), -np.cos(el) * np.sin(az), np.sin(el)])
        target = np.array([20.0, 45.0, -45.0])
        body_T_cam = look_at(target + 700.0 * view, target, up=(0, 0, 1))
        return self.nominal_world_T_body @ body_T_cam

    def capture_joints(self) -> np.ndarray:
        target = self.capture_camera_pose() @ invert(self.flange_T_camera)
        from .kinematics import JOINT_LIMITS_DEG

        lo, hi = np.array(JOINT_LIMITS_DEG, float).T
        starts = np.random.default_rng(0).uniform(lo, hi, size=(300, 6))
        for seed in starts:  # numerical IK from deterministic random starts
            q = inverse_kinematics(target, seed)
            if q is not None:
                return q
        raise RuntimeError("simulated cell: capture pose out of reach")

    def place_piece(self, rng: np.random.Generator, capture_joints, section_mm=(90.0, 90.0), exact: bool = True):
        """Clamp a new piece near the nominal place (yaw +-5°, tilt +-2°, +-20 mm); returns its true WCS."""
        beam = random_beam(rng, section_mm, size_tolerance_mm=0.0 if exact else 2.0)
        spec = random_scene(rng, section_mm, camera=self.camera, beam=beam, side_seen="side0")  # the capture view
        from ..kuka import abc_to_rotation

        jitter = make_transform(abc_to_rotation(rng.uniform(-5, 5), rng.uniform(-2, 2), rng.uniform(-2, 2)),
                                rng.uniform(-20, 20, 3))
        world_T_body = self.nominal_world_T_body @ jitter
        world_T_camera = forward_kinematics(capture_joints) @ self.flange_T_camera
        self.piece = dataclasses.replace(spec, world_T_body=world_T_body, floor_z_world_mm=None,
                                         body_T_camera=invert(world_T_body) @ world_T_camera)
        self.show = "piece"
        return true_wcs(beam, world_T_body, spec.side_seen)

    def render(self, world_T_camera: np.ndarray, rng: np.random.Generator) -> Cloud:
        if self.show == "board":
            xyz, rgb = render_board(self.board, invert(world_T_camera) @ self.base_T_board,
                                    self.board_camera or self.camera, rng)
            return Cloud(xyz, rgb)
        if self.piece is None:
            raise RuntimeError("no piece in the simulated cell")
        spec = dataclasses.replace(self.piece, body_T_camera=invert(self.piece.world_T_body) @ world_T_camera)
        return render_scan(spec, rng).cloud


def calibration_joint_poses(cell: SimulatedCell, n: int = 20, seed: int = 3) -> list[list[float]]:
    """Joint poses from which the camera sees the board, 500-800 mm away, from varied directions (by IK)."""
    rng = np.random.default_rng(seed)
    from ..transforms import look_at

    c, r = cell.board.inner
    centre = cell.base_T_board @ np.array([(c - 1) * 15.0, (r - 1) * 15.0, 0.0, 1.0])
    poses, seed_q = [], np.array([0.0, -60.0, 100.0, 0.0, 50.0, 0.0])
    normal = -cell.base_T_board[:3, 2]  # printed face points to -z of the board frame
    while len(poses) < n:
        tilt, az, dist = np.radians(rng.uniform(8, 35)), rng.uniform(0, 2 * np.pi), rng.uniform(550, 750)
        e1 = np.cross(normal, [1.0, 0, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(normal, e1)
        view = np.cos(tilt) * normal + np.sin(tilt) * (np.cos(az) * e1 + np.sin(az) * e2)
        base_T_cam = look_at(centre[:3] + dist * view, centre[:3], up=(0, 0, 1))
        base_T_cam[:3, :3] = base_T_cam[:3, :3] @ axis_angle_matrix([0, 0, 1], rng.uniform(-30, 30))
        q = inverse_kinematics(base_T_cam @ invert(cell.flange_T_camera), seed_q)
        if q is not None:
            poses.append([round(float(v), 4) for v in q])
    return poses

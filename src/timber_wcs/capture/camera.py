"""Camera interface: connect, apply capture settings, capture an organized cloud with colour.

``ZividCamera`` (the ``zivid`` SDK, optional extra), ``SimulatedCamera`` (renders the simulated cell from the
robot's real flange pose) and ``ReplayCamera`` (recorded captures, for CI and users without hardware).
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import numpy as np

from ..errors import DeviceError
from ..io.clouds import Cloud, read_cloud


class Camera(Protocol):
    camera_id: str
    native_format: str  # file format of original_pointcloud: "zdf", "npz" or "ply"

    def apply_settings(self, path: Path | None) -> None: ...
    def capture(self) -> Cloud: ...
    def save_native(self, path: Path) -> Path: ...


class _SavesLastCloud:
    """``save_native`` for cameras whose native format is a plain cloud file: the last capture as .npz/.ply."""

    _last: Cloud | None = None

    def save_native(self, path: Path) -> Path:
        from ..io.clouds import write_cloud

        if self._last is None:
            raise DeviceError("nothing captured yet")
        return write_cloud(path, self._last)


class SimulatedCamera(_SavesLastCloud):
    """Renders ``cell`` (``capture.cell.SimulatedCell``) from where the robot's flange really is."""

    native_format = "npz"

    def __init__(self, cell, robot, rng: np.random.Generator | int | None = 0, fail: str | None = None) -> None:
        if fail == "not_connected":
            raise DeviceError("camera not connected (simulated) — check the cable and that no other program uses it")
        self.cell, self.robot, self.fail = cell, robot, fail
        self.rng = np.random.default_rng(rng)
        self.camera_id = cell.camera_id
        self._last: Cloud | None = None

    def apply_settings(self, path: Path | None) -> None:
        if path is not None and not Path(path).is_file():
            raise DeviceError(f"camera settings file not found: {path}")

    def capture(self) -> Cloud:
        if self.fail == "timeout":
            raise DeviceError("camera capture timed out after 10 s (simulated) — check the camera and its network")
        world_T_camera = self.robot.true_base_T_flange() @ self.cell.flange_T_camera
        self._last = self.cell.render(world_T_camera, self.rng)
        return self._last


class ReplayCamera(_SavesLastCloud):
    """Plays back ``capture_NNN.npz|ply`` files of a folder in order (the folder's camera_id.txt names it)."""

    native_format = "npz"

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self._files = sorted([*self.folder.glob("capture_*.npz"), *self.folder.glob("capture_*.ply")])
        if not self._files:
            raise DeviceError(f"replay folder {self.folder} has no capture_NNN.npz/.ply files")
        idf = self.folder / "camera_id.txt"
        self.camera_id = idf.read_text().strip() if idf.exists() else "replay"
        self._next = 0
        self._last: Cloud | None = None

    def apply_settings(self, path: Path | None) -> None:
        pass

    def capture(self) -> Cloud:
        if self._next >= len(self._files):
            raise DeviceError(f"replay folder {self.folder}: no more captures ({len(self._files)} played)")
        self._last = read_cloud(self._files[self._next])
        self._next += 1
        return self._last


class ZividCamera:
    """A Zivid camera through its SDK (``pip install 'timber-wcs[zivid]'`` and the Zivid SDK runtime)."""

    native_format = "zdf"

    def __init__(self, serial: str | None = None) -> None:
        try:
            import zivid
        except ImportError:
            raise DeviceError("the Zivid driver needs the Zivid SDK — pip install 'timber-wcs[zivid]' and install "
                              "the SDK runtime from zivid.com") from None
        try:
            self._app = zivid.Application()
            self._cam = self._app.connect_camera(serial_number=serial) if serial else self._app.connect_camera()
        except RuntimeError as exc:
            raise DeviceError(f"camera not connected ({exc})") from None
        self._zivid = zivid
        self._settings = zivid.Settings(acquisitions=[zivid.Settings.Acquisition()])
        self.camera_id = str(self._cam.info.serial_number)
        self._frame = None

    def apply_settings(self, path: Path | None) -> None:
        if path is not None:
            self._settings = self._zivid.Settings.load(str(path))

    def capture(self) -> Cloud:
        try:
            self._frame = self._cam.capture(self._settings)
        except RuntimeError as exc:
            raise DeviceError(f"capture failed ({exc})") from None
        pc = self._frame.point_cloud()
        return Cloud(np.asarray(pc.copy_data("xyz"), np.float32), np.asarray(pc.copy_data("rgba"))[..., :3])

    def save_native(self, path: Path) -> Path:
        assert self._frame is not None
        self._frame.save(str(path))
        return path

"""Point cloud files: organized PLY / NPZ (read and write) and Zivid ZDF (read, needs the Zivid SDK).

An organized cloud is (rows, cols, 3) float32 in millimetres, NaN where the camera has no data; pixel
(r, c) of the camera image is point (r, c). Unorganized clouds are (N, 3).
"""

from __future__ import annotations

import io
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .yamlio import write_text_atomic

_ORGANIZED = re.compile(rb"^comment\s+organized\s+rows\s+(\d+)\s+cols\s+(\d+)\s*$", re.MULTILINE)
UNIT_SCALE_TO_MM = {"mm": 1.0, "m": 1000.0}


@dataclass(frozen=True)
class Cloud:
    """Points and optional colours.

    xyz : (rows, cols, 3) or (N, 3) float32, mm, NaN = no data.
    rgb : same leading shape, 3 uint8 channels, or None.
    """

    xyz: np.ndarray
    rgb: np.ndarray | None = None

    @property
    def organized(self) -> bool:
        return self.xyz.ndim == 3

    @property
    def shape(self) -> tuple[int, ...]:
        return self.xyz.shape[:-1]

    def scaled(self, factor: float) -> Cloud:
        return Cloud((self.xyz * np.float32(factor)).astype(np.float32), self.rgb)


def _check_xyz(xyz: np.ndarray, source: str) -> np.ndarray:
    if xyz.ndim not in (2, 3) or xyz.shape[-1] != 3:
        raise InputError(f"{source}: 'xyz' must have shape (rows, cols, 3) or (N, 3), got {xyz.shape}")
    if not np.issubdtype(xyz.dtype, np.floating):
        raise InputError(f"{source}: 'xyz' must be floating point, got {xyz.dtype}")
    if np.isinf(xyz).any():
        raise InputError(f"{source}: 'xyz' contains infinite values (use NaN for missing points)")
    return xyz.astype(np.float32, copy=False)


def _check_rgb(rgb: np.ndarray | None, xyz: np.ndarray, source: str) -> np.ndarray | None:
    if rgb is None:
        return None
    rgb = np.asarray(rgb)
    if rgb.shape[:-1] != xyz.shape[:-1] or rgb.shape[-1] not in (3, 4):
        raise InputError(f"{source}: 'rgb' shape {rgb.shape} does not match 'xyz' shape {xyz.shape}")
    return rgb[..., :3].astype(np.uint8, copy=False)


def read_cloud(path: str | Path, unit: str = "mm") -> Cloud:
    """Read a cloud from .npz, .ply or .zdf and return it in millimetres.

    ``unit`` is the unit stored in the file ("mm" or "m"); Zivid files are always mm.
    """
    p = Path(path)
    if unit not in UNIT_SCALE_TO_MM:
        raise InputError(f"cloud unit must be one of {sorted(UNIT_SCALE_TO_MM)}, got {unit!r}")
    if not p.is_file():
        raise InputError(f"point cloud not found: {p}")
    suffix = p.suffix.lower()
    if suffix == ".npz":
        cloud = _read_npz(p)
    elif suffix == ".ply":
        cloud = _read_ply(p)
    elif suffix == ".zdf":
        return _read_zdf(p)
    else:
        raise InputError(f"{p}: unknown point cloud format '{suffix}' (use .ply, .npz or .zdf)")
    scale = UNIT_SCALE_TO_MM[unit]
    return cloud if scale == 1.0 else cloud.scaled(scale)


def _read_npz(p: Path) -> Cloud:
    try:
        with np.load(p, allow_pickle=False) as f:
            if "xyz" not in f:
                raise InputError(f"{p}: NPZ has no 'xyz' array (found: {', '.join(f.files) or 'nothing'})")
            xyz = _check_xyz(f["xyz"], str(p))
            rgb = _check_rgb(f.get("rgb", None), xyz, str(p))
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise InputError(f"{p}: corrupt or unreadable NPZ ({exc})") from None
    return Cloud(xyz, rgb)


def _read_ply(p: Path) -> Cloud:
    import trimesh  # imported here: it is slow to import and only PLY needs it

    raw = p.read_bytes()
    end = raw.find(b"end_header")
    if not raw.startswith(b"ply") or end < 0:
        raise InputError(f"{p}: not a PLY file (no 'ply' magic or no 'end_header')")
    header = raw[:end]
    try:
        geom = trimesh.load(io.BytesIO(raw), file_type="ply", process=False)
        vertices = np.asarray(geom.vertices, dtype=np.float32)
    except Exception as exc:  # trimesh raises many types on corrupt data
        raise InputError(f"{p}: corrupt PLY ({type(exc).__name__}: {exc})") from None
    if vertices.ndim != 2 or vertices.shape[0] == 0:
        raise InputError(f"{p}: PLY holds no vertices")
    colors = getattr(geom, "colors", None)
    if colors is None or len(colors) != len(vertices):
        visual = getattr(geom, "visual", None)
        colors = getattr(visual, "vertex_colors", None)
    rgb = None
    if colors is not None and len(colors) == len(vertices) and b"red" in header:
        rgb = np.asarray(colors)[:, :3].astype(np.uint8)
    m = _ORGANIZED.search(header)
    xyz = _check_xyz(vertices, str(p))
    if m:
        rows, cols = int(m.group(1)), int(m.group(2))
        if rows * cols != len(vertices):
            raise InputError(
                f"{p}: header says organized {rows}x{cols} = {rows * cols} points, file has {len(vertices)}"
            )
        xyz = xyz.reshape(rows, cols, 3)
        rgb = None if rgb is None else rgb.reshape(rows, cols, 3)
    return Cloud(xyz, rgb)


def _read_zdf(p: Path) -> Cloud:
    try:
        import zivid  # optional extra
    except ImportError:
        raise InputError(
            f"{p}: reading .zdf needs the Zivid SDK — pip install 'timber-wcs[zivid]' (and the Zivid SDK "
            "runtime), or export the frame as .ply/.npz from Zivid Studio"
        ) from None
    app = zivid.Application()  # noqa: F841 - the SDK needs a live Application for Frame()
    frame = zivid.Frame(str(p))
    pc = frame.point_cloud()
    xyz = _check_xyz(np.asarray(pc.copy_data("xyz")), str(p))
    rgb = np.asarray(pc.copy_data("rgba"))[..., :3]
    return Cloud(xyz, rgb.astype(np.uint8))


def write_cloud(path: str | Path, cloud: Cloud, compress: bool = False) -> Path:
    """Write a cloud atomically: .npz (``xyz``, ``rgb``) or binary .ply (organized comment kept)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".npz":
        buf = io.BytesIO()
        arrays = {"xyz": cloud.xyz.astype(np.float32)}
        if cloud.rgb is not None:
            arrays["rgb"] = cloud.rgb.astype(np.uint8)
        (np.savez_compressed if compress else np.savez)(buf, **arrays)
        return write_text_atomic(p, buf.getvalue())
    if suffix == ".ply":
        return write_text_atomic(p, ply_bytes(cloud))
    raise InputError(f"{p}: cannot write point cloud format '{suffix}' (use .ply or .npz)")


def ply_bytes(cloud: Cloud) -> bytes:
    """Binary little-endian PLY of a cloud; organized clouds get ``comment organized rows R cols C``."""
    import trimesh

    pts = cloud.xyz.reshape(-1, 3).astype(np.float32)
    colors = None
    if cloud.rgb is not None:
        rgb = cloud.rgb.reshape(-1, 3)
        colors = np.concatenate([rgb, np.full((len(rgb), 1), 255, np.uint8)], axis=1)
    data = trimesh.exchange.ply.export_ply(trimesh.PointCloud(pts, colors=colors), encoding="binary")
    if cloud.organized:
        rows, cols = cloud.shape
        comment = f"comment organized rows {rows} cols {cols}\n".encode()
        data = data.replace(b"element vertex", comment + b"element vertex", 1)
    return data

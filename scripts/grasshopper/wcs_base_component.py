# r: pyyaml
"""timber-wcs BASE for Grasshopper (Rhino 8 Python 3 script component).

Input:  path        — str, the output_parameters.yaml written by `wcs compute` / `wcs measure`
        max_age_min — optional float, refuse results older than this (minutes, default 120)
Output: base_plane  — Rhino.Geometry.Plane at the measured WCS (use as KUKA|prc BASE / hardcoded base)
        width, height — float, mm (update the tenon geometry)
        xyzabc      — [X, Y, Z, A, B, C] (mm, degrees; KUKA R = Rz(A)·Ry(B)·Rx(C))
        ok          — bool: True only for a complete, checked, recent result
        message     — str: the verdict, or why ok is False

The arithmetic is plain Python (no Rhino), so the same file runs outside Rhino with rhino3dm for tests:
``runpy.run_path(this_file, init_globals={"path": ...})``. CPython 3.9 syntax, as Rhino 8 runs.
"""

import datetime
import math
import os

try:  # inside Rhino / Grasshopper
    import Rhino.Geometry as rg  # noqa: N813 - RhinoCommon and rhino3dm share the name rg here
except ImportError:  # outside Rhino: the same objects from rhino3dm
    import rhino3dm as rg

import yaml

KEYS = ("X", "Y", "Z", "A", "B", "C", "Width", "Height")


def kuka_axes(a_deg, b_deg, c_deg):
    """Columns of R = Rz(A)·Ry(B)·Rx(C): the x, y and z axes of the frame (unit vectors)."""
    a, b, c = (math.radians(v) for v in (a_deg, b_deg, c_deg))
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    x = (ca * cb, sa * cb, -sb)
    y = (ca * sb * sc - sa * cc, sa * sb * sc + ca * cc, cb * sc)
    z = (ca * sb * cc + sa * sc, sa * sb * cc - ca * sc, cb * cc)
    return x, y, z


def read_result(file_path, max_age_minutes=120.0, now=None):
    """(values dict, message) for a good result, or (None, reason)."""
    if not file_path or not os.path.isfile(str(file_path)):
        return None, f"no result file at {file_path!r} — run wcs measure first"
    try:
        with open(str(file_path), encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except Exception as exc:  # noqa: BLE001 - any unreadable file is a refusal with its reason
        return None, f"cannot read {file_path}: {exc}"
    if not isinstance(data, dict):
        return None, f"{file_path} is not a timber-wcs result"
    for k in KEYS:
        v = data.get(k)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return None, f"{file_path}: key {k} missing or not a number"
    quality = data.get("quality") or {}
    if quality.get("verdict") != "ok":
        return None, f"result refused by timber-wcs (verdict {quality.get('verdict')!r})"
    stamp = (data.get("provenance") or {}).get("computed_at")
    if stamp and max_age_minutes:
        try:
            t = datetime.datetime.fromisoformat(str(stamp))
            now = now or datetime.datetime.now(datetime.timezone.utc)
            age = (now - t).total_seconds() / 60.0
        except ValueError:
            return None, f"{file_path}: unreadable computed_at {stamp!r}"
        if age > max_age_minutes:
            return None, f"result is {age:.0f} min old (limit {max_age_minutes:.0f} min) — measure this piece again"
    v = {k: float(data[k]) for k in KEYS}
    return v, (f"ok: BASE X {v['X']:.2f} Y {v['Y']:.2f} Z {v['Z']:.2f} A {v['A']:.3f} B {v['B']:.3f} "
               f"C {v['C']:.3f}, section {v['Width']:.2f} x {v['Height']:.2f} mm")


def make_plane(v):
    x, y, _ = kuka_axes(v["A"], v["B"], v["C"])
    return rg.Plane(rg.Point3d(v["X"], v["Y"], v["Z"]), rg.Vector3d(*x), rg.Vector3d(*y))


# --- component body: Grasshopper sets `path` (and optionally `max_age_min`) as globals -----------------
_path = globals().get("path")
_age = globals().get("max_age_min") or 120.0
_values, message = read_result(_path, _age)
ok = _values is not None
if ok:
    base_plane = make_plane(_values)
    width, height = _values["Width"], _values["Height"]
    xyzabc = [_values[k] for k in ("X", "Y", "Z", "A", "B", "C")]
else:
    base_plane, width, height, xyzabc = None, None, None, None

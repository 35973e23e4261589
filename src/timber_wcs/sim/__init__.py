"""Synthetic timber scans with ground truth: a clamped beam end as a Zivid 2 M70 sees it.

``simulate_scan(rng)`` is the entry point; everything random comes from the one ``rng`` argument.
"""

from .scene import SceneSpec, SimulatedScan, random_scene, render_scan, simulate_scan  # noqa: F401
from .timber import BeamSpec, random_beam  # noqa: F401

"""timber-wcs: measure a timber piece's workpiece coordinate system (KUKA BASE) from a 3D scan.

Units are millimetres and degrees at every interface. Transforms are named ``a_T_b``: a 4x4 matrix
that maps coordinates in frame b into frame a (``p_a = a_T_b @ p_b``).
"""

__version__ = "0.1.0"

# timber-wcs camera-to-robot calibration settings (wcs calibrate / wcs verify-calibration). mm and degrees.
calibration:
  mode: eye-in-hand            # eye-in-hand (camera on the flange) or eye-to-hand (fixed camera, board on the flange)
  board:                       # checkerboard: inner corners cols x rows; charuco: squares cols x rows
    kind: checkerboard
    cols: 9
    rows: 6
    square_mm: 30.0
  # verdict thresholds
  min_poses: 4                 # fewer poses with the board found: fail
  recommended_poses: 10        # fewer: warn
  residual_mm_warn: 0.5        # median per-pose 3D corner residual
  residual_mm_fail: 2.0
  residual_deg_warn: 0.1       # median per-pose rotation residual
  residual_deg_fail: 0.5
  min_axis_spread: 0.15        # relative-rotation axes must span 3D: 2nd/1st singular value below this = degenerate
  outlier_mad: 4.0             # pose rejected when its residual > median + 4 x 1.4826 MAD (and > 0.5 mm)

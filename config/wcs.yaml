# timber-wcs solver settings (wcs compute / wcs measure). Every length in mm, every angle in degrees.
# These are the built-in defaults; copy this file, edit it and pass it with --config, or override a
# single value with --set key=value. Unknown keys are an error.
solver:
  # --- where to look
  crop_length_mm: 200.0          # length of beam kept behind the end face, along the beam's own axis
  max_section_mm: 400.0          # largest section side a face may span
  up_hint_world: [0.0, 0.0, 1.0] # roughly the top face's outward normal, robot world/base frame
  max_top_tilt_deg: 45.0         # the top face's normal lies within this angle of up_hint_world
  beam_axis_hint_world: null     # optional [x, y, z]: from the end face into the material
  # --- face detection on a coarse grid
  coarse_pitch_mm: 2.0           # sample spacing used to find the faces
  normal_tolerance_deg: 15.0     # normals within this angle belong to one face direction
  min_segment_points: 150        # smallest coarse patch considered a face
  detect_orthogonality_deg: 10.0 # how far from 90° candidate faces may be during detection
  max_edge_gap_mm: 10.0          # a face must come this close to its edges with the other two faces
  # --- final fit at full resolution
  edge_margin_mm: 5.0            # points this close to a neighbouring face (rounded arris) are not used
  fit_band_mm: 3.0               # candidate points lie this close to a face's first plane
  ransac_threshold_mm: 1.0       # RANSAC inlier distance
  ransac_iterations: 256
  min_face_points: 1000          # inliers each face needs at full resolution
  # --- section
  section_corner_trim: 0.15      # share of each section edge ignored at either end (rounded corners)
  # --- checks that refuse a result (exit code 2, no output_parameters.yaml)
  max_squareness_deviation_deg: 3.0  # |angle between two faces - 90°|
  max_plane_rms_mm: 0.8
  max_origin_sigma_mm: 0.3       # 1-sigma, bootstrap
  max_axis_sigma_deg: 0.1        # 1-sigma, bootstrap
  min_section_mm: 20.0
  bootstrap_samples: 200
  seed: 0                        # all randomness (RANSAC, bootstrap) is seeded: same scan, same result

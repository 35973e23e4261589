"""Camera-to-robot (hand-eye) calibration: boards, detection, solvers, datasets, results."""

# timber-wcs robot cell (wcs calibrate live runs, wcs capture, wcs measure). Joint angles A1..A6 in degrees.
cell:
  robot: simulated          # simulated (KR 210 R3100-2 model) or robodk
  robodk_robot_name: ""     # the robot item's name in the RoboDK station (robodk driver)
  camera: simulated         # simulated, zivid or replay
  camera_settings: null     # Zivid capture settings YAML (zivid driver)
  replay_folder: null       # folder of capture_NNN.npz (replay driver)
  simulator_seed: 7         # the simulated cell (camera mount, board) — the same in every run
  capture_joints_deg: [9.5562, -98.452, 133.1238, -247.394, -40.7854, 0.5333]   # made for the simulated cell (SimulatedCell.capture_joints)
  original_pointcloud_format: npz   # npz or ply (zivid saves .zdf)
  # 20 poses from which the camera sees the calibration board (made for the simulated cell by
  # capture.cell.calibration_joint_poses; replace them with your own cell's poses)
  calibration_joints_deg:
    - [8.5526, -92.8829, 123.6479, -7.99, 48.9033, 89.1595]
    - [-2.9559, -93.696, 132.3065, 34.2224, 33.8123, 7.5488]
    - [5.8781, -82.1045, 116.7394, 9.6831, 50.9214, -2.8725]
    - [-1.5637, -75.4033, 112.8492, 29.6952, 63.3545, -53.8234]
    - [8.7638, -71.5772, 100.7626, 8.6558, 77.2111, -61.4311]
    - [5.9312, -65.1019, 101.339, 14.8997, 79.6255, -71.4528]
    - [7.7349, -88.4718, 124.5203, -3.1882, 40.7968, 53.5947]
    - [-5.9309, -88.4219, 124.5552, 34.1944, 47.3487, -5.104]
    - [4.6918, -99.1257, 134.9048, 0.2069, 32.5382, -265.5428]
    - [-0.6008, -77.2239, 111.0953, 26.1075, 66.0368, -60.2371]
    - [-1.7748, -92.1979, 129.1774, 25.8936, 37.4061, 20.0619]
    - [-3.1389, -89.3382, 129.7512, 36.7506, 36.6638, -3.211]
    - [8.7291, -95.4908, 129.3879, -7.7586, 36.6156, 64.7973]
    - [-3.553, -100.2806, 139.4212, 48.9471, 26.7724, -17.9514]
    - [4.4281, -74.1488, 109.1482, 18.171, 68.6811, -73.4048]
    - [3.3223, -95.8268, 131.6593, 13.8525, 31.2876, 24.1809]
    - [-1.2068, -77.4788, 116.7656, 28.8722, 54.5012, -25.8923]
    - [-5.4654, -74.4653, 114.9497, 34.9707, 59.8838, -20.122]
    - [1.5795, -98.0702, 134.5229, 18.0503, 28.646, 32.4317]
    - [-6.4625, -84.384, 119.2309, 33.9687, 55.3564, -21.4501]
  beam_axis_hint_world: [1.0, 0.0, 0.0]   # pieces are clamped along the cell's X: tells the end face from the side

# Newer College multi-camera dataset, Quad-Hard (collection 1).
# Values from ../shared/DATASETS.md; [3P] = from a third party's config: check
# them against your bag with `hylivo info` and the dataset's calibration.
name: newer_college_quad_hard
frontend: sd
sensors:
  topics:
    imu: /alphasense_driver_ros/imu            # BMI085, ~200 Hz
    lidar: /os_cloud_node/points               # Ouster OS0-128, 1024 columns, 10 Hz, stamp = scan start
    camera: /alphasense_driver_ros/cam0        # 720x540 mono, ~30 Hz (some bags: .../cam0/compressed)
  imu:
    accel_unit: m/s2
  lidar:
    # LiDAR in the Alphasense IMU frame [3P]: R = diag(1, -1, -1), t = (-0.037, -0.008, -0.026)
    T_imu_lidar:
      - [1.0, 0.0, 0.0, -0.037]
      - [0.0, -1.0, 0.0, -0.008]
      - [0.0, 0.0, -1.0, -0.026]
      - [0.0, 0.0, 0.0, 1.0]
    time_field: t          # Ouster: uint32 ns since scan start
    time_unit: ns
    time_reference: relative
  camera:
    model: equidistant     # Kalibr pinhole + equidistant, cam0, collection 1 [3P]
    width: 720
    height: 540
    fx: 352.779
    fy: 354.609
    cx: 359.035
    cy: 260.546
    distortion: [-0.04217, -0.00413, 0.00179, -0.00063]
    # LiDAR -> cam0 [3P]
    T_cam_lidar:
      - [0.00343924, -0.00100547, 1.00001724, 0.08622284]
      - [0.99999964, 0.00601285, 0.00344522, 0.05557528]
      - [-0.00601642, 0.99998142, 0.00098474, 0.01659839]
      - [0.0, 0.0, 0.0, 1.0]
lio:
  voxel_size_m: 0.5        # indoor/campus root voxel (DESIGN.md §4)

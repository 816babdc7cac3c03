# MARS-LVIG AMvalley03 (aerial, Livox Avia). Values from ../shared/DATASETS.md;
# FAST-LIVO2's tuned values for this dataset are marked [3P].
name: mars_lvig_amvalley03
frontend: sd
sensors:
  topics:
    imu: /livox/imu                          # Avia built-in IMU, accelerations in g
    lidar: /livox/lidar                      # livox_ros_driver/CustomMsg, 10 Hz
    camera: /left_camera/image/compressed    # 2448x2048
  imu:
    accel_unit: g
    accel_noise: 2.0       # [3P] FAST-LIVO2 acc_cov for MARS-LVIG
    gyro_noise: 0.1        # [3P] FAST-LIVO2 gyr_cov for MARS-LVIG
  lidar:
    # LiDAR in IMU: R = I, t = (0.04165, 0.02326, -0.0284)
    T_imu_lidar:
      - [1.0, 0.0, 0.0, 0.04165]
      - [0.0, 1.0, 0.0, 0.02326]
      - [0.0, 0.0, 1.0, -0.0284]
      - [0.0, 0.0, 0.0, 1.0]
  camera:
    model: pinhole_radtan
    width: 2448
    height: 2048
    scale: 0.25            # run at 612x512 (the learned models still see 640x480)
    fx: 1453.88
    fy: 1452.85
    cx: 1182.53
    cy: 1045.82
    distortion: [-0.052, 0.1168, 0.0015, 0.00013]
    T_cam_lidar:
      - [-0.0022464, -0.9997299, -0.0231319, -0.0025563]
      - [-0.0084211, 0.0231501, -0.9996966, 0.0567484]
      - [0.9999620, -0.0020509, -0.0084708, -0.0512149]
      - [0.0, 0.0, 0.0, 1.0]
    time_offset_s: -0.1
    initial_exposure_s: 0.0132
run:
  start_skip_s: 68.0       # skip the opening hover
lio:
  voxel_size_m: 2.0        # [3P] aerial root voxel
  local_map: true          # sliding local map for the long flight
vio:
  img_point_cov: 1000.0    # [3P]

# SubT-MRS cave sequences (raw bags: VLP-16 packets). Values from
# ../shared/DATASETS.md; [3P] = third-party config, check with `hylivo info`.
# Camera intrinsics and camera<->LiDAR extrinsics ship with each sequence's
# calibration files: replace the camera block below with them (the values
# here are a generic 640x480 fisheye placeholder, not a calibration).
name: subt_mrs_cave
frontend: sd
sensors:
  topics:
    imu: /imu/data                  # ~200 Hz (some bags: /cmu_sp1/imu/data)
    lidar: /velodyne_packets        # velodyne_msgs/VelodyneScan, VLP-16 (some: /cmu_sp1/velodyne_packets,
                                    # prepared bags: /velodyne_points PointCloud2)
    camera: /camera_1/image_raw     # bgr8 640x480, ~24 Hz, fisheye (some: /cmu_sp1/camera_1/image_raw)
  imu:
    accel_unit: m/s2
  lidar:
    # LiDAR in IMU [3P]: R = I, t = (0.080, 0.029, 0.030)
    T_imu_lidar:
      - [1.0, 0.0, 0.0, 0.080]
      - [0.0, 1.0, 0.0, 0.029]
      - [0.0, 0.0, 1.0, 0.030]
      - [0.0, 0.0, 0.0, 1.0]
  camera:
    model: equidistant
    width: 640
    height: 480
    fx: 320.0               # placeholder: use the sequence's calibration
    fy: 320.0
    cx: 320.0
    cy: 240.0
    distortion: [0.0, 0.0, 0.0, 0.0]
lio:
  voxel_size_m: 0.5

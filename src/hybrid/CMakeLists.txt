hylivo_library(hybrid
  SOURCES pose_ransac.cpp lidar_association.cpp tracks.cpp frontend.cpp hybrid_updater.cpp local_mapping.cpp
  PUBLIC_DEPS hylivo::common hylivo::vio hylivo::features)

hylivo_test(hybrid
  SOURCES tests/test_pose_ransac.cpp tests/test_lidar_association.cpp tests/test_tracks.cpp
          tests/test_frontend.cpp tests/test_hybrid_updater.cpp
  DEPS hylivo::hybrid)

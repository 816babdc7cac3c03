hylivo_library(hybrid
  SOURCES pose_ransac.cpp lidar_association.cpp tracks.cpp frontend.cpp prefetch.cpp hybrid_updater.cpp local_mapping.cpp track_refinement.cpp
  PUBLIC_DEPS hylivo::common hylivo::vio hylivo::features hylivo::glue)

hylivo_test(hybrid
  SOURCES tests/test_pose_ransac.cpp tests/test_lidar_association.cpp tests/test_tracks.cpp
          tests/test_frontend.cpp tests/test_prefetch.cpp tests/test_hybrid_updater.cpp tests/test_track_refinement.cpp
  DEPS hylivo::hybrid)

# End to end through the simulator, the bag reader and the pipeline: modules
# above this one, used by this test only (linked by name at generate time).
# Every configuration end to end on a short simulation (about 1 min on 2 cores; -DHYLIVO_HYBRID_E2E=OFF skips it).
option(HYLIVO_HYBRID_E2E "Build the hybrid end-to-end test (simulator + pipeline)" ON)
if(HYLIVO_HYBRID_E2E AND EXISTS ${PROJECT_SOURCE_DIR}/src/sim/CMakeLists.txt
   AND EXISTS ${PROJECT_SOURCE_DIR}/src/pipeline/CMakeLists.txt AND EXISTS ${PROJECT_SOURCE_DIR}/src/eval/CMakeLists.txt)
  hylivo_test(hybrid_e2e
    SOURCES tests/test_hybrid_e2e.cpp
    DEPS hylivo::hybrid hylivo::pipeline hylivo::sim hylivo::eval hylivo::io
    LABELS e2e
    TIMEOUT 300)
endif()

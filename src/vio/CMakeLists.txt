hylivo_library(vio
  SOURCES camera.cpp image.cpp visual_map.cpp warp.cpp photometric.cpp sparse_direct.cpp retrieve.cpp
          map_points.cpp
  PUBLIC_DEPS hylivo::common hylivo::lio hylivo_deps::opencv Eigen3::Eigen)

hylivo_test(vio
  SOURCES tests/test_camera.cpp tests/test_photometric.cpp tests/test_sparse_direct.cpp tests/test_allocation.cpp
  DEPS hylivo::vio)
hylivo_test(vio_lio_sd SOURCES tests/test_lio_sd.cpp DEPS hylivo::vio hylivo::lio_testing TIMEOUT 120)
hylivo_benchmark(vio SOURCES bench/bench_vio.cpp DEPS hylivo::vio)
hylivo_benchmark(vio_e2e SOURCES bench/bench_vio_e2e.cpp DEPS hylivo::vio hylivo::lio_testing)

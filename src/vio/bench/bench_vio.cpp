// Speed of the sparse-direct update per 640x480 frame (target: median ≤ 7 ms).
// A rendered room sequence (textured walls, known poses, the prior offset by
// a few centimetres) is processed in order; the per-frame VIO time from
// FrameStats is reported as counters (median and mean over the run) next to
// Google Benchmark's wall time per frame.
#include <algorithm>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <hylivo/vio/sparse_direct.hpp>

#include "../tests/synthetic_scene.hpp"

namespace {

using hylivo::vio::testing::Room;

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct SequenceFrame {
  hylivo::ImageFrame image;
  hylivo::lio::State truth;
  std::vector<Eigen::Vector3d> points, normals;
  std::vector<unsigned char> on_plane;
};

const std::vector<SequenceFrame>& sequence(const hylivo::SensorConfig& sensors) {
  static const std::vector<SequenceFrame> frames = [&] {
    const hylivo::vio::Camera camera(sensors.camera);
    const Room room;
    std::vector<SequenceFrame> out(40);
    for (std::size_t k = 0; k < out.size(); ++k) {
      const double s = static_cast<double>(k);
      SequenceFrame& f = out[k];
      f.truth.p_world_imu = Eigen::Vector3d(-1.0 + 0.05 * s, 0.3 * std::sin(0.1 * s), 1.5);
      f.truth.R_world_imu = Eigen::AngleAxisd(0.02 * s, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      Eigen::Matrix3d R;
      Eigen::Vector3d p;
      hylivo::vio::testing::camera_of(sensors, f.truth, R, p);
      f.image.stamp = static_cast<hylivo::TimeNs>(k) * 100'000'000;
      f.image.image = room.render(camera, R, p, 1.0 + 0.2 * std::sin(0.2 * s));
      room.scan(camera, R, p, 12, f.points, f.normals, f.on_plane);
    }
    return out;
  }();
  return frames;
}

void BM_SparseDirectFrame(benchmark::State& bm) {
  const hylivo::SensorConfig sensors = hylivo::vio::testing::scene_sensors();
  const auto& frames = sequence(sensors);
  std::vector<double> vio_ms, cpu_ms;
  std::map<std::string, std::vector<double>> stage_ms;
  const std::pair<hylivo::Column, const char*> stages[] = {
      {hylivo::Column::kRetrieveMs, "retrieve"},       {hylivo::Column::kJacobianUpdateMs, "jacobian_update"},
      {hylivo::Column::kGenerateMs, "generate"},       {hylivo::Column::kUpdateMapPointsMs, "update_points"},
      {hylivo::Column::kUpdateRefPatchMs, "ref_patch"}};
  std::unique_ptr<hylivo::vio::SparseDirectUpdater> sd;
  std::size_t k = 0;
  hylivo::lio::State x;
  for (auto _ : bm) {
    if (k % frames.size() == 0) {
      bm.PauseTiming();
      sd = std::make_unique<hylivo::vio::SparseDirectUpdater>(sensors, hylivo::vio::VioConfig{});
      bm.ResumeTiming();
    }
    const SequenceFrame& f = frames[k % frames.size()];
    hylivo::lio::State prior = f.truth;
    prior.p_world_imu += Eigen::Vector3d(0.02, -0.01, 0.01);
    prior.P = hylivo::lio::StateMatrix::Identity() * 1e-3;
    prior.inv_exposure = k % frames.size() == 0 ? 1.0 : x.inv_exposure;
    x = prior;
    hylivo::lio::LidarFrameContext lidar;
    lidar.points_world = &f.points;
    lidar.normals_world = &f.normals;
    lidar.on_plane = &f.on_plane;
    hylivo::FrameStats stats;
    const double cpu0 = thread_cpu_ms();
    sd->update(f.image, lidar, x, stats);
    const double cpu = thread_cpu_ms() - cpu0;
    if (k % frames.size() != 0) {
      vio_ms.push_back(stats.get(hylivo::Column::kVioTotalMs));
      cpu_ms.push_back(cpu);
      for (const auto& [column, name] : stages) stage_ms[name].push_back(stats.get(column));
      stage_ms["patches_used"].push_back(stats.get(hylivo::Column::kVioPatchesUsed));
    }
    ++k;
  }
  if (!vio_ms.empty()) {
    bm.counters["median_vio_ms"] = median(vio_ms);
    bm.counters["median_cpu_ms"] = median(cpu_ms);
    for (const auto& [name, values] : stage_ms) bm.counters[name] = median(values);
    double sum = 0.0;
    for (const double v : vio_ms) sum += v;
    bm.counters["mean_vio_ms"] = sum / static_cast<double>(vio_ms.size());
  }
}
BENCHMARK(BM_SparseDirectFrame)->Unit(benchmark::kMillisecond)->Iterations(120);

/// vio.illumination_window_px: the 4-level pyramid of a 640x480 frame with the local-mean division (Arg:
/// the window; 0 = raw, the difference is the normalisation's cost).
void BM_NormalizeIllumination(benchmark::State& bm) {
  cv::Mat gray(480, 640, CV_8UC1);
  cv::randu(gray, 0, 255);
  hylivo::vio::ImagePyramid pyramid;
  hylivo::vio::LocalNormalisation normalise;  // the update's level and floor
  normalise.window = static_cast<int>(bm.range(0));
  std::vector<double> cpu_ms;
  for (auto _ : bm) {
    const double cpu0 = thread_cpu_ms();
    pyramid.build(gray, 4, nullptr, normalise);
    cpu_ms.push_back(thread_cpu_ms() - cpu0);
  }
  bm.counters["median_cpu_ms"] = median(cpu_ms);
}
BENCHMARK(BM_NormalizeIllumination)->Arg(0)->Arg(35)->Unit(benchmark::kMillisecond)->Iterations(200);

}  // namespace

BENCHMARK_MAIN();

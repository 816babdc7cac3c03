#include <hylivo/lio/testing/lio_driver.hpp>

#include <hylivo/common/timer.hpp>

namespace hylivo::lio::testing {

namespace {
struct Driver : SequenceSink {
  LioEstimator& lio;
  const StepCallback& on_step;
  std::vector<LidarScan> waiting;  ///< scans whose end the IMU has not reached
  std::vector<RawPoint> points;
  int steps = 0;
  Driver(LioEstimator& l, const StepCallback& cb) : lio(l), on_step(cb) {}

  void imu(const ImuSample& s) override {
    lio.add_imu(s);
    while (!waiting.empty() && lio.initialized()) {
      const LidarScan& scan = waiting.front();
      const TimeNs end = scan.points.empty() ? scan.stamp : scan.stamp + scan.points.back().offset_ns;
      if (end > lio.imu_time()) break;
      points.clear();
      for (const LidarPoint& p : scan.points) points.push_back({{p.x, p.y, p.z}, scan.stamp + p.offset_ns});
      FrameStats stats;
      stats.stamp = end;
      hylivo::Stopwatch sw;
      lio.predict(end);
      const double propagate_ms = sw.elapsed_ms();
      lio.update(points, stats);
      stats.set(Column::kLioPropagateMs, propagate_ms);
      stats.set(Column::kLioTotalMs, stats.get(Column::kLioTotalMs) + propagate_ms);
      ++steps;
      if (on_step) on_step(lio, stats);
      waiting.erase(waiting.begin());
    }
  }
  void scan(const LidarScan& s) override {
    if (lio.initialized()) waiting.push_back(s);
  }
};
}  // namespace

int drive_lio(SyntheticWorld& world, double duration_s, LioEstimator& lio, const StepCallback& on_step) {
  Driver d(lio, on_step);
  play(world, duration_s, d);
  return d.steps;
}

}  // namespace hylivo::lio::testing

// Speed of the feature front-ends at 640 x 480 (issue 4 targets: ORB extract
// <= 10 ms, XFeat extract <= 80 ms, MNN 4096 x 4096 x 64 <= 20 ms).
// Each benchmark reports the process's peak resident memory (peak_rss_MB);
// run one benchmark per process (--benchmark_filter) for per-model peaks.
#include <sys/resource.h>

#include <filesystem>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <hylivo/features/mnn.hpp>
#include <hylivo/features/models.hpp>
#include <hylivo/features/orb.hpp>
#include <hylivo/features/superpoint.hpp>
#include <hylivo/features/xfeat.hpp>

namespace hylivo::features {
namespace {

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

cv::Mat test_image(int index) {
  const auto path = std::filesystem::path(HYLIVO_SOURCE_DIR) / "testdata/images" /
                    ("image" + std::to_string(index) + ".png");
  return cv::imread(path.string(), cv::IMREAD_UNCHANGED);
}

void finish(benchmark::State& state) { state.counters["peak_rss_MB"] = peak_rss_mb(); }

void BM_OrbExtract(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const cv::Mat image = test_image(1);
  if (image.empty()) return state.SkipWithError("test image not found");
  OrbExtractor orb(OrbConfig{});
  Features f;
  for (auto _ : state) {
    orb.extract(image, f);
    benchmark::DoNotOptimize(f.keypoints.data());
  }
  state.counters["keypoints"] = static_cast<double>(f.keypoints.size());
  finish(state);
}
BENCHMARK(BM_OrbExtract)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_HammingMatch(benchmark::State& state) {
  OrbExtractor orb(OrbConfig{});
  Features a;
  Features b;
  const cv::Mat ia = test_image(1);
  const cv::Mat ib = test_image(2);
  if (ia.empty() || ib.empty()) return state.SkipWithError("test images not found");
  orb.extract(ia, a);
  orb.extract(ib, b);
  HammingMatcher matcher(HammingConfig{});
  std::vector<Match> out;
  for (auto _ : state) {
    matcher.match(a, b, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["matches"] = static_cast<double>(out.size());
  finish(state);
}
BENCHMARK(BM_HammingMatch)->Unit(benchmark::kMillisecond);

/// Args: threads (OpenCV's and TBB's), then for XFeat the backend (0: native, 1: opencv).
template <class E>
void run_extractor(benchmark::State& state, const char* model, bool backend_arg = false) {
  const auto path = find_model(model, FeaturesConfig{});
  const cv::Mat image = test_image(1);
  if (!path || image.empty()) return state.SkipWithError("model or test image not found");
  FeaturesConfig config;
  config.threads = static_cast<int>(state.range(0));
  if (backend_arg) config.xfeat.backend = state.range(1) == 0 ? "native" : "opencv";
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(config.threads));
  E extractor(*path, config);
  Features f;
  extractor.extract(image, f);  // warm-up: first forward allocates the network's buffers
  for (auto _ : state) {
    extractor.extract(image, f);
    benchmark::DoNotOptimize(f.keypoints.data());
  }
  state.counters["keypoints"] = static_cast<double>(f.keypoints.size());
  finish(state);
}

void BM_XFeatExtract(benchmark::State& state) { run_extractor<XFeatExtractor>(state, "xfeat", true); }
BENCHMARK(BM_XFeatExtract)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "opencv"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_SuperPointExtract(benchmark::State& state) { run_extractor<SuperPointExtractor>(state, "superpoint"); }
BENCHMARK(BM_SuperPointExtract)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_XFeatPostprocess(benchmark::State& state) {
  const auto path = find_model("xfeat", FeaturesConfig{});
  const cv::Mat image = test_image(1);
  if (!path || image.empty()) return state.SkipWithError("model or test image not found");
  XFeatExtractor extractor(*path, FeaturesConfig{});
  Features f;
  extractor.extract(image, f);
  const XFeatDense dense = extractor.dense();
  XFeatScratch scratch;
  XFeatConfig config;
  config.threshold = static_cast<double>(state.range(0)) / 1000.0;
  for (auto _ : state) {
    xfeat_postprocess(dense, config, scratch, f);
    benchmark::DoNotOptimize(f.keypoints.data());
  }
  finish(state);
}
BENCHMARK(BM_XFeatPostprocess)->Arg(1)->Arg(50)->Unit(benchmark::kMillisecond);

Features random_unit(int n, int d, std::uint64_t seed) {
  Features f;
  f.descriptors.create(n, d, CV_32F);
  cv::RNG rng(seed);
  rng.fill(f.descriptors, cv::RNG::NORMAL, 0.0, 1.0);
  for (int i = 0; i < n; ++i) cv::normalize(f.descriptors.row(i), f.descriptors.row(i));
  return f;
}

/// Args: threads, kernel (0: auto/AVX2, 1: portable).
void BM_Mnn4096(benchmark::State& state) {
  const Features a = random_unit(4096, 64, 1);
  const Features b = random_unit(4096, 64, 2);
  const int threads = static_cast<int>(state.range(0));
  cv::setNumThreads(threads);
  MnnMatcher matcher(MnnConfig{}, threads, state.range(1) == 0 ? GemmKernel::kAuto : GemmKernel::kPortable);
  std::vector<Match> out;
  matcher.match(a, b, out);
  for (auto _ : state) {
    matcher.match(a, b, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["matches"] = static_cast<double>(out.size());
  state.counters["simd"] = simd_kernel_available() && state.range(1) == 0 ? 1 : 0;
  finish(state);
}
BENCHMARK(BM_Mnn4096)->Args({1, 0})->Args({2, 0})->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hylivo::features

BENCHMARK_MAIN();

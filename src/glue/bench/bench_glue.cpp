// Speed of the transformer matchers at 1024 x 1024 keypoints (640 x 480 image):
// SuperPoint-LightGlue (random full-size 9 x 256 x 4 weights; full depth and
// adaptive), SuperGlue outdoor (random 9 self/cross pairs), LighterGlue-L3
// (trained weights, real XFeat features). Counters: workspace bytes of the
// matcher and the peak resident memory of the process.
#include <random>

#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <hylivo/features/safetensors.hpp>
#include <hylivo/glue/matchers.hpp>
#include <hylivo/glue/random_weights.hpp>

namespace hylivo::glue {
namespace {

constexpr int kPoints = 1024;

features::Features random_features(int n, int dim, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(0.F, 640.F), y(0.F, 480.F), s(0.F, 1.F);
  std::normal_distribution<float> g;
  features::Features f;
  f.image_size = {640, 480};
  for (int i = 0; i < n; ++i) f.keypoints.push_back({x(rng), y(rng), s(rng)});
  f.descriptors = cv::Mat(n, dim, CV_32F);
  for (int i = 0; i < n; ++i) {
    float* row = f.descriptors.ptr<float>(i);
    float norm = 0.F;
    for (int j = 0; j < dim; ++j) {
      row[j] = g(rng);
      norm += row[j] * row[j];
    }
    for (int j = 0; j < dim; ++j) row[j] /= std::sqrt(norm);
  }
  return f;
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

void run(benchmark::State& state, int threads, features::Matcher& matcher, const features::Features& a,
         const features::Features& b, std::size_t workspace) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  std::vector<features::Match> out;
  matcher.match(a, b, out);
  for (auto _ : state) {
    matcher.match(a, b, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["matches"] = static_cast<double>(out.size());
  state.counters["workspace_MiB"] = static_cast<double>(workspace) / (1024.0 * 1024.0);
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}

void BM_LightGlueSuperPoint(benchmark::State& state) {
  const bool adaptive = state.range(0) != 0;
  LightGlueOptions options;
  if (!adaptive) options.depth_confidence = options.width_confidence = -1.F;
  LightGlueMatcher matcher("lightglue", LightGlueWeights::from_tensors(random_lightglue_tensors({}, 7)), options);
  const auto a = random_features(kPoints, 256, 1);
  const auto b = random_features(kPoints, 256, 2);
  std::vector<features::Match> out;
  matcher.match(a, b, out);
  run(state, static_cast<int>(state.range(1)), matcher, a, b, matcher.network().workspace_bytes());
}
BENCHMARK(BM_LightGlueSuperPoint)
    ->ArgNames({"adaptive", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SuperGlueOutdoor(benchmark::State& state) {
  SuperGlueMatcher matcher(SuperGlueWeights::from_tensors(random_superglue_tensors({}, 7), 4), {});
  const auto a = random_features(kPoints, 256, 1);
  const auto b = random_features(kPoints, 256, 2);
  std::vector<features::Match> out;
  matcher.match(a, b, out);
  run(state, static_cast<int>(state.range(0)), matcher, a, b, matcher.network().workspace_bytes());
}
BENCHMARK(BM_SuperGlueOutdoor)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LighterGlue(benchmark::State& state) {
  const std::string dir = std::string(HYLIVO_SHARED_DIR) + "/testdata/lighterglue/";
  LightGlueMatcher matcher("lighterglue", load_lightglue(dir + "lighterglue_L3.safetensors"), {});
  const auto in = features::SafeTensors::load(dir + "inputs.safetensors");
  features::Features f[2];
  for (int i = 0; i < 2; ++i) {
    const auto k = in.f32("keypoints" + std::to_string(i) + "_pixels");
    const auto d = in.f32("desc" + std::to_string(i));
    f[i].image_size = {640, 480};
    for (int p = 0; p < kPoints; ++p) f[i].keypoints.push_back({k[2 * p], k[2 * p + 1], 1.F});
    f[i].descriptors = cv::Mat(kPoints, 64, CV_32F, const_cast<float*>(d.data())).clone();
  }
  std::vector<features::Match> out;
  matcher.match(f[0], f[1], out);
  run(state, static_cast<int>(state.range(0)), matcher, f[0], f[1], matcher.network().workspace_bytes());
}
BENCHMARK(BM_LighterGlue)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hylivo::glue

BENCHMARK_MAIN();

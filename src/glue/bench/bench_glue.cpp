// Speed of the transformer matchers at 1024 x 1024 keypoints (640 x 480 image):
// SuperPoint-LightGlue (random full-size 9 x 256 x 4 weights; full depth and
// adaptive), SuperGlue outdoor (random 9 self/cross pairs), LighterGlue-L3
// (trained weights, real XFeat features). Counters: workspace bytes of the
// matcher and the peak resident memory of the process. CPU time is that of the
// whole process (all threads): on an idle machine, wall time ~ CPU time / threads.
#include <random>

#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <hylivo/features/models.hpp>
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

template <class Network>
void run(benchmark::State& state, int threads, features::Matcher& matcher, const features::Features& a,
         const features::Features& b, const Network& network) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  std::vector<features::Match> out;
  matcher.match(a, b, out);
  for (auto _ : state) {
    matcher.match(a, b, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["matches"] = static_cast<double>(out.size());
  state.counters["workspace_MiB"] = static_cast<double>(network.workspace_bytes()) / (1024.0 * 1024.0);
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}

void BM_LightGlueSuperPoint(benchmark::State& state) {
  const bool adaptive = state.range(0) != 0;
  LightGlueOptions options;
  if (!adaptive) options.depth_confidence = options.width_confidence = -1.F;
  LightGlueMatcher matcher("lightglue", LightGlueWeights::from_tensors(random_lightglue_tensors({}, 7)), options);
  const auto a = random_features(kPoints, 256, 1);
  const auto b = random_features(kPoints, 256, 2);
  run(state, static_cast<int>(state.range(1)), matcher, a, b, matcher.network());
  state.counters["layers_run"] = matcher.result().layers_run;
  state.counters["kept_points"] = static_cast<double>(matcher.result().kept0.size() + matcher.result().kept1.size());
}
BENCHMARK(BM_LightGlueSuperPoint)
    ->ArgNames({"adaptive", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Adaptive depth with an exit forced after layer 4 of 9 (token-confidence biases
// -20 before layer 3, +20 at layer 3: nobody is confident, then everybody):
// the cost of a pass that stops early, which random weights never trigger.
void BM_LightGlueSuperPointStopAfter4(benchmark::State& state) {
  TensorMap tensors = random_lightglue_tensors({}, 7);
  for (int l = 0; l < 8; ++l) {
    tensors.tensors["token_confidence." + std::to_string(l) + ".token.0.bias"].values[0] = l < 3 ? -20.F : 20.F;
  }
  LightGlueMatcher matcher("lightglue", LightGlueWeights::from_tensors(tensors), {});
  const auto a = random_features(kPoints, 256, 1);
  const auto b = random_features(kPoints, 256, 2);
  run(state, static_cast<int>(state.range(0)), matcher, a, b, matcher.network());
  state.counters["layers_run"] = matcher.result().layers_run;
}
BENCHMARK(BM_LightGlueSuperPointStopAfter4)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_SuperGlueOutdoor(benchmark::State& state) {
  SuperGlueMatcher matcher(SuperGlueWeights::from_tensors(random_superglue_tensors({}, 7), 4), {});
  const auto a = random_features(kPoints, 256, 1);
  const auto b = random_features(kPoints, 256, 2);
  run(state, static_cast<int>(state.range(0)), matcher, a, b, matcher.network());
}
BENCHMARK(BM_SuperGlueOutdoor)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_LighterGlue(benchmark::State& state) {
  // The shipped weights and the best XFeat features of the repository's test images (testdata/).
  const auto weights = features::repository_models() / features::model_spec("lighterglue").file;
  LightGlueMatcher matcher("lighterglue", load_lightglue(weights.string()), {});
  const auto in = features::SafeTensors::load(std::string(HYLIVO_SOURCE_DIR) + "/testdata/xfeat/sparse.safetensors");
  features::Features f[2];
  for (int i = 0; i < 2; ++i) {
    const auto k = in.f32("keypoints" + std::to_string(i + 1));
    const auto d = in.f32("descriptors" + std::to_string(i + 1));
    f[i].image_size = {640, 480};
    for (int p = 0; p < kPoints; ++p) f[i].keypoints.push_back({k[2 * p], k[2 * p + 1], 1.F});
    f[i].descriptors = cv::Mat(kPoints, 64, CV_32F, const_cast<float*>(d.data())).clone();
  }
  run(state, static_cast<int>(state.range(0)), matcher, f[0], f[1], matcher.network());
}
BENCHMARK(BM_LighterGlue)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
}  // namespace hylivo::glue

BENCHMARK_MAIN();

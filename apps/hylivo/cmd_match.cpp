// hylivo match: run one extractor + matcher pair on two images, draw the
// matches (PNG), print counts and timing.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/features/pairs.hpp>
#include <hylivo/features/registry.hpp>

#if __has_include(<hylivo/glue/register.hpp>)
#include <hylivo/glue/register.hpp>
#define HYLIVO_MATCH_HAS_GLUE 1
#endif

#include "command.hpp"

namespace hylivo::cli {
namespace {

struct MatchArgs {
  std::string image_a, image_b, pair = "orb_hd", out, model_dir;
  int threads = 0;
  int repeat = 1;
  int max_draw = 200;
};

cv::Mat read_image(const std::string& path) {
  if (!std::filesystem::exists(path)) fail(ErrorCode::kFileNotFound, "match: image {} does not exist", path);
  cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) fail(ErrorCode::kBadData, "match: cannot decode {} (use PNG, JPEG or another format OpenCV reads)", path);
  if (image.depth() != CV_8U) image.convertTo(image, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  return image;
}

bool registered_matcher(std::string_view name) {
  const auto names = features::matcher_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::unique_ptr<features::Matcher> make_pair_matcher(const features::PairSpec& pair, const features::FeaturesConfig& c) {
  if (!registered_matcher(pair.matcher)) {
    std::string available;
    for (const features::PairSpec& p : features::pair_specs()) {
      if (registered_matcher(p.matcher)) available += fmt::format("{}{}", available.empty() ? "" : ", ", p.name);
    }
    fail(ErrorCode::kUnsupported,
         "match: pair {} needs the '{}' matcher of the glue module, which this build does not include "
         "(pairs available in this build: {})",
         pair.name, pair.matcher, available);
  }
  return features::make_matcher(std::string(pair.matcher), c);
}

void write_outputs(const MatchArgs& a, const cv::Mat& ia, const cv::Mat& ib, const features::Features& fa,
                   const features::Features& fb, const std::vector<features::Match>& matches) {
  std::filesystem::create_directories(a.out);
  const auto to_cv = [](const features::Features& f) {
    std::vector<cv::KeyPoint> kps;
    for (const auto& k : f.keypoints) kps.emplace_back(k.x, k.y, 1.F, -1.F, k.score);
    return kps;
  };
  std::vector<features::Match> drawn = matches;
  std::sort(drawn.begin(), drawn.end(), [](const auto& x, const auto& y) { return x.confidence > y.confidence; });
  if (a.max_draw > 0 && static_cast<int>(drawn.size()) > a.max_draw) drawn.resize(static_cast<std::size_t>(a.max_draw));
  std::vector<cv::DMatch> dm;
  for (const auto& m : drawn) dm.emplace_back(m.index_a, m.index_b, 1.F - m.confidence);
  cv::Mat canvas;
  cv::drawMatches(ia, to_cv(fa), ib, to_cv(fb), dm, canvas, cv::Scalar::all(-1), cv::Scalar::all(-1),
                  std::vector<char>(), cv::DrawMatchesFlags::NOT_DRAW_SINGLE_POINTS);
  const std::filesystem::path png = std::filesystem::path(a.out) / fmt::format("matches_{}.png", a.pair);
  if (!cv::imwrite(png.string(), canvas)) fail(ErrorCode::kIo, "match: cannot write {}", png.string());
  const std::filesystem::path csv = std::filesystem::path(a.out) / fmt::format("matches_{}.csv", a.pair);
  std::ofstream out(csv);
  if (!out) fail(ErrorCode::kIo, "match: cannot write {}", csv.string());
  out << "index_a,x_a,y_a,index_b,x_b,y_b,confidence\n";
  for (const auto& m : matches) {
    const auto& p = fa.keypoints[static_cast<std::size_t>(m.index_a)];
    const auto& q = fb.keypoints[static_cast<std::size_t>(m.index_b)];
    out << fmt::format("{},{},{},{},{},{},{}\n", m.index_a, p.x, p.y, m.index_b, q.x, q.y, m.confidence);
  }
  fmt::print("wrote {} ({} of {} matches drawn) and {}\n", png.string(), drawn.size(), matches.size(), csv.string());
}

void run_match(const MatchArgs& a) {
  if (a.out.empty()) fail(ErrorCode::kUsage, "match: --out DIR is required (the folder for the PNG and CSV)");
  if (a.repeat < 1) fail(ErrorCode::kUsage, "match: --repeat must be >= 1");
  features::register_builtin();
#ifdef HYLIVO_MATCH_HAS_GLUE
  glue::register_glue();
#endif
  const features::PairSpec& pair = features::find_pair(a.pair);
  features::FeaturesConfig config;
  config.model_dir = a.model_dir;
  config.threads = a.threads;
  const cv::Mat ia = read_image(a.image_a);
  const cv::Mat ib = read_image(a.image_b);
  auto matcher = make_pair_matcher(pair, config);
  auto extractor = features::make_extractor(std::string(pair.extractor), config);
  features::Features fa;
  features::Features fb;
  std::vector<features::Match> matches;
  double t_a = 0.0, t_b = 0.0, t_m = 0.0;
  for (int r = 0; r < a.repeat; ++r) {
    Stopwatch watch;
    extractor->extract(ia, fa);
    t_a += watch.lap_ms();
    extractor->extract(ib, fb);
    t_b += watch.lap_ms();
    matcher->match(fa, fb, matches);
    t_m += watch.lap_ms();
  }
  const double n = a.repeat;
  fmt::print("pair {} ({} + {})\n", pair.name, pair.extractor, pair.matcher);
  fmt::print("  image A {}x{}: {} keypoints, extract {:.1f} ms\n", ia.cols, ia.rows, fa.keypoints.size(), t_a / n);
  fmt::print("  image B {}x{}: {} keypoints, extract {:.1f} ms\n", ib.cols, ib.rows, fb.keypoints.size(), t_b / n);
  fmt::print("  matches {}: match {:.1f} ms{}\n", matches.size(), t_m / n,
             a.repeat > 1 ? fmt::format(" (mean of {} runs)", a.repeat) : std::string(" (first run, includes warm-up)"));
  write_outputs(a, ia, ib, fa, fb, matches);
}

void setup_match(CLI::App& sub) {
  auto args = std::make_shared<MatchArgs>();
  sub.add_option("IMAGE_A", args->image_a, "first image")->required();
  sub.add_option("IMAGE_B", args->image_b, "second image")->required();
  sub.add_option("--pair", args->pair, "extractor + matcher: orb_hd, sp_sg, sp_lg, xfeat_mnn, xfeat_lg")
      ->capture_default_str();
  sub.add_option("--out", args->out, "output folder (matches_<pair>.png, matches_<pair>.csv)");
  sub.add_option("--model-dir", args->model_dir, "models directory searched first (as features.model_dir)");
  sub.add_option("--threads", args->threads, "OpenCV / matcher threads (0: library default)")->capture_default_str();
  sub.add_option("--repeat", args->repeat, "run this many times and print mean timings")->capture_default_str();
  sub.add_option("--max-draw", args->max_draw, "draw at most this many matches, best first (0: all)")
      ->capture_default_str();
  sub.callback([args] { run_match(*args); });
}

const bool registered = register_command(
    {"match", "match two images with one feature pair; draw the matches, print counts and timing", 75, &setup_match});

}  // namespace
}  // namespace hylivo::cli

// The hybrid updater on a textured ground plane (ORB + Hamming): it keeps an
// accurate prior accurate, corrects a LiDAR-like drift along an unobserved
// axis, does no harm on images without usable structure, and gives the same
// result whether prefetch() ran first or not.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/hybrid/hybrid_updater.hpp>

#include "plane_scene.hpp"

namespace hylivo::hybrid {
namespace {

constexpr double kDt = 0.1;

std::unique_ptr<HybridUpdater> make(const testing::PlaneScene& scene, const HybridConfig& config = HybridConfig{},
                                    const vio::VioConfig& vio = vio::VioConfig{}) {
  features::FeaturesConfig fc;
  return make_hybrid_updater("orb_hd", scene.sensors(), vio, fc, config);
}

struct Step {
  double error_m = 0.0;       ///< position error after the update
  double prior_error_m = 0.0;
  FrameStats stats;
  UpdateOutcome outcome = UpdateOutcome::kNoCorrespondences;
};

/// Runs `frames` camera frames. The prior of frame k is the true motion
/// applied to the posterior of frame k-1 plus `drift_x` along x (an
/// unobservable LiDAR direction); the scan is placed with that prior, as
/// the LIO step would. `garbage`: every image is noise.
std::vector<Step> run(lio::VisualUpdater& updater, testing::PlaneScene& scene, int frames, double drift_x,
                      bool garbage = false, bool prepare_first = false,
                      const std::function<void(int, cv::Mat&)>& edit = {}) {
  std::vector<Step> out;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
  cv::RNG rng(3);
  for (int k = 0; k < frames; ++k) {
    const double t = k * kDt;
    const lio::State truth = scene.truth(t);
    lio::State state = truth;
    error.x() += k > 0 ? drift_x : 0.0;
    state.p_world_imu += error;
    scene.scan(truth, 0.02);
    // Scan points placed with the prior pose: shifted by the prior's error.
    std::vector<Eigen::Vector3d> shifted = *scene.context(0).points_world;
    for (auto& p : shifted) p += error;
    lio::LidarFrameContext ctx = scene.context(truth.stamp);
    ctx.points_world = &shifted;
    ImageFrame image = scene.render(truth, truth.stamp);
    if (garbage) rng.fill(image.image, cv::RNG::UNIFORM, 0, 255);
    if (edit) edit(k, image.image);
    Step s;
    s.stats.stamp = truth.stamp;
    s.prior_error_m = error.norm();
    if (prepare_first) updater.prefetch(image);
    updater.update(image, ctx, state, s.stats);
    error = state.p_world_imu - truth.p_world_imu;
    s.error_m = error.norm();
    const auto* hybrid = dynamic_cast<const HybridUpdater*>(&updater);
    if (hybrid != nullptr) s.outcome = hybrid->last_info().outcome;
    if (hybrid != nullptr && std::getenv("HYBRID_TEST_VERBOSE") != nullptr) {
      const HybridFrameInfo& i = hybrid->last_info();
      std::printf("k=%d prior=%.4f post=%.4f outcome=%d corr=%d inl=%d patches=%d carried=%d created=%d rms %.2f->%.2f feat=%.0f\n", k,
                  s.prior_error_m, s.error_m, static_cast<int>(i.outcome), i.correspondences, i.inliers, i.patches,
                  i.carried, i.created, i.prior_rms_px, i.post_rms_px, s.stats.get(Column::kFeatureNum));
    }
    out.push_back(s);
  }
  return out;
}

TEST(HybridUpdater, KeepsAnAccuratePriorAccurate) {
  testing::PlaneScene scene;
  auto updater = make(scene);
  const auto steps = run(*updater, scene, 12, 0.0);
  int applied = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_LT(steps[k].error_m, 0.01) << "frame " << k;
    applied += steps[k].outcome == UpdateOutcome::kApplied ? 1 : 0;
  }
  EXPECT_GE(applied, 9);
  const FrameStats& f = steps.back().stats;
  EXPECT_GT(f.get(Column::kFeatureNum), 300.0);
  EXPECT_GT(f.get(Column::kInitialMatches), 50.0);
  EXPECT_GT(f.get(Column::kInlierMatches), 0.8 * f.get(Column::kInitialMatches));
  EXPECT_GT(f.get(Column::kSparseMapSize), 20.0);
  for (const Column c : {Column::kFeatureExtractionMs, Column::kFeatureWaitMs, Column::kMatchingMs,
                         Column::kGeometricValidationMs,
                         Column::kRetrieveMs, Column::kJacobianUpdateMs, Column::kGenerateMs,
                         Column::kUpdateMapPointsMs, Column::kUpdateRefPatchMs, Column::kVioTotalMs}) {
    EXPECT_TRUE(f.has(c)) << kColumnNames[static_cast<std::size_t>(c)];
  }
  EXPECT_EQ(steps.front().stats.get(Column::kInitialMatches), 0.0);  // nothing to match on the first frame
}

/// The drift and persistence tests below create up to 400 map points per frame (the default was 400 until
/// the benchmark showed 100 better in the cave, hybrid README). On this plane, at 1-2 cm of drift per
/// frame, 100 corrects slightly less (2.3 mm instead of < 2 mm at frames 18-19; with the reprojection
/// update 8.4 mm instead of < 7 mm), and creation, not reuse, then limits how long the short-lived
/// variant's points live (6 against 4 frames): these tests are about the mechanisms, not that setting.
HybridConfig abundant(HybridConfig c = HybridConfig{}) {
  c.max_map_points = 400;
  return c;
}

TEST(HybridUpdater, CorrectsDriftAlongAnUnobservedAxis) {
  testing::PlaneScene scene;
  auto updater = make(scene, abundant());
  const int frames = 20;
  const double drift = 0.02;  // 2 cm per frame: 38 cm after 20 frames without the camera
  const auto steps = run(*updater, scene, frames, drift);
  for (std::size_t k = 1; k < steps.size(); ++k) {
    EXPECT_EQ(steps[k].outcome, UpdateOutcome::kApplied) << "frame " << k;
    // < 2 mm on raw images; 2.4 mm at frames 18-19 with the illumination normalisation (the default)
    EXPECT_LT(steps[k].error_m, 0.15 * drift) << "frame " << k << ", prior error " << steps[k].prior_error_m;
  }
}

// The reprojection update of the inliers (hybrid.reprojection_sigma_px): the same drift is corrected, to
// within a third of a frame's drift (the patches alone: a tenth; a keypoint's LiDAR anchor sits up to half
// the 3x3 window beside it, 1.7 px RMS here, and a map point now keeps its anchor while it is tracked: up to
// 5.9 mm at frame 18), and the posterior differs from the patches-only one.
TEST(HybridUpdater, ReprojectionUpdateCorrectsDriftAlongAnUnobservedAxis) {
  HybridConfig with;
  with.reprojection_sigma_px = 5.0;
  with.reprojection_gate_fraction = 0.0;  // every frame
  HybridConfig without;
  without.reprojection_sigma_px = 0.0;  // the paper's method: the patches alone
  testing::PlaneScene scene_a, scene_b;
  auto geometric = make(scene_a, abundant(with));
  auto patches = make(scene_b, abundant(without));
  const double drift = 0.02;
  const auto a = run(*geometric, scene_a, 20, drift);
  const auto b = run(*patches, scene_b, 20, drift);
  double differ = 0.0;
  for (std::size_t k = 1; k < a.size(); ++k) {
    EXPECT_EQ(a[k].outcome, UpdateOutcome::kApplied) << "frame " << k;
    EXPECT_LT(a[k].error_m, 0.35 * drift) << "frame " << k << ", prior error " << a[k].prior_error_m;
    differ = std::max(differ, std::abs(a[k].error_m - b[k].error_m));
  }
  EXPECT_GT(differ, 1e-6);
}

// hybrid.reprojection_gate_fraction: the reprojection update runs only in the frames where sparse-direct's
// patch gate (under the prior) rejects that fraction of its candidates. Under an accurate prior on steady
// images it never runs (the same posterior as the patches alone); a strong non-linear brightness change
// (grey levels cubed, which ORB's intensity comparisons do not see) makes the gate reject the patches and
// the update run in those frames. (A prior off by more than a patch's reach trips the gate as well.)
TEST(HybridUpdater, ReprojectionUpdateRunsWhereThePatchGateFails) {
  HybridConfig gated;
  gated.reprojection_sigma_px = 5.0;
  HybridConfig without;
  without.reprojection_sigma_px = 0.0;
  testing::PlaneScene scene_a, scene_b, scene_c;
  auto a_updater = make(scene_a, abundant(gated));
  auto b_updater = make(scene_b, abundant(without));
  const auto a = run(*a_updater, scene_a, 12, 0.0);
  const auto b = run(*b_updater, scene_b, 12, 0.0);
  for (std::size_t k = 1; k < a.size(); ++k) {
    EXPECT_EQ(a[k].stats.get(Column::kHybridReprojection), 0.0) << "frame " << k;
    EXPECT_EQ(a[k].error_m, b[k].error_m) << "frame " << k;
  }
  const auto cube = [](int k, cv::Mat& image) {
    if (k < 8) return;
    cv::Mat f;
    image.convertTo(f, CV_32F, 1.0 / 255.0);
    cv::pow(f, 3.0, f);
    f.convertTo(image, CV_8U, 255.0);
  };
  auto c_updater = make(scene_c, abundant(gated));
  const auto c = run(*c_updater, scene_c, 12, 0.0, false, false, cube);
  int ran = 0;
  for (std::size_t k = 1; k < c.size(); ++k) {
    const bool on = c[k].stats.get(Column::kHybridReprojection) == 1.0;
    if (k < 8) {
      EXPECT_FALSE(on) << "frame " << k;
    }
    ran += on ? 1 : 0;
    EXPECT_LT(c[k].error_m, 0.005) << "frame " << k;
  }
  EXPECT_GE(ran, 1);
}

// hybrid.reprojection_gate_spread: the reprojection update also runs where sparse-direct's candidates change
// brightness unevenly (the robust spread of their log brightness ratios to their references). From frame
// `from` on, a brightness ramp across the image, 20 % darker at one side, the dark side alternating frame by
// frame (a patch's reference, taken in another frame, disagrees by up to ln 0.8 against the common factor).
// With the fraction gate out of the way (1: only when every candidate fails), and the spread taken frame by
// frame, the update runs in those frames and in none before, and, while it runs, on refined tracks; with
// the spread smoothed over the default second, one uneven frame does not turn it on; with the gate off
// it never runs. On raw images (vio.illumination_window_px 0): the normalisation takes a smooth ramp out.
TEST(HybridUpdater, ReprojectionUpdateRunsWhereTheLightChangesUnevenly) {
  struct Outcome {
    int before = 0, after = 0, refined = 0;  // frames with the update before / from the change; refined tracks
  };
  const auto run_with = [](double spread, double time_s, int from, int to) {
    const auto uneven = [from, to](int k, cv::Mat& image) {
      if (k < from || k >= to) return;
      for (int x = 0; x < image.cols; ++x) {
        const double towards_dark = (k % 2 == 0 ? x : image.cols - 1 - x) / (image.cols - 1.0);
        cv::Mat column = image.col(x);
        column.convertTo(column, -1, 1.0 - 0.2 * towards_dark);
      }
    };
    HybridConfig c;
    c.reprojection_sigma_px = 5.0;
    c.reprojection_gate_fraction = 1.0;
    c.reprojection_gate_spread = spread;
    c.reprojection_spread_time_s = time_s;
    vio::VioConfig raw;
    raw.illumination_window_px = 0;
    testing::PlaneScene scene;
    auto updater = make(scene, abundant(c), raw);
    const auto steps = run(*updater, scene, 12, 0.0, false, false, uneven);
    Outcome out;
    for (std::size_t k = 1; k < steps.size(); ++k) {
      EXPECT_LT(steps[k].error_m, 0.005) << "frame " << k;
      const bool on = steps[k].stats.get(Column::kHybridReprojection) == 1.0;
      (static_cast<int>(k) < from ? out.before : out.after) += on ? 1 : 0;
      const double refined = steps[k].stats.get(Column::kTracksRefined);
      if (std::isfinite(refined)) out.refined += static_cast<int>(refined);
    }
    return out;
  };
  const Outcome per_frame = run_with(0.05, 1e-3, 8, 12);
  EXPECT_EQ(per_frame.before, 0);
  EXPECT_GE(per_frame.after, 3);
  EXPECT_GT(per_frame.refined, 20);
  const Outcome smoothed = run_with(0.05, 1.0, 8, 9);
  EXPECT_EQ(smoothed.before + smoothed.after, 0);
  const Outcome off = run_with(0.0, 1e-3, 8, 12);
  EXPECT_EQ(off.before + off.after, 0);
  EXPECT_EQ(off.refined, 0);
}

TEST(HybridUpdater, RefinedTracksCarryTheReprojectionUpdate) {
  // With hybrid.refine_tracks the matched keypoints are aligned with the previous image; the reprojection
  // update (in every frame here) runs on those and corrects a drift along the unobserved axis as well.
  HybridConfig refined;
  refined.reprojection_sigma_px = 3.0;
  refined.reprojection_gate_fraction = 0.0;
  refined.refine_tracks = true;
  testing::PlaneScene scene;
  auto updater = make(scene, abundant(refined));
  const auto steps = run(*updater, scene, 12, 0.004);
  int refined_total = 0;
  for (std::size_t k = 1; k < steps.size(); ++k) {
    const double n = steps[k].stats.get(Column::kTracksRefined);
    EXPECT_TRUE(std::isfinite(n)) << "frame " << k;
    refined_total += std::isfinite(n) ? static_cast<int>(n) : 0;
    EXPECT_EQ(steps[k].stats.get(Column::kHybridReprojection), 1.0) << "frame " << k;
    EXPECT_LT(steps[k].error_m, 0.01) << "frame " << k;
  }
  EXPECT_GE(refined_total, 50);
}

/// Making an updater with the default config changed by `spoil` throws hylivo::Error.
void expect_config_error(const std::function<void(HybridConfig&)>& spoil) {
  testing::PlaneScene scene;
  HybridConfig bad;
  spoil(bad);
  EXPECT_THROW(make(scene, bad), Error);
}

TEST(HybridUpdater, NegativeRefineGradientIsAConfigError) {
  expect_config_error([](HybridConfig& c) { c.refine_min_gradient_dn = -1.0; });
}

TEST(HybridUpdater, NegativeGateSpreadOrNonPositiveSmoothingIsAConfigError) {
  expect_config_error([](HybridConfig& c) { c.reprojection_gate_spread = -0.1; });
  expect_config_error([](HybridConfig& c) { c.reprojection_spread_time_s = 0.0; });
}

TEST(HybridUpdater, ReprojectionGateFractionOutsideZeroToOneIsAConfigError) {
  expect_config_error([](HybridConfig& c) { c.reprojection_gate_fraction = 1.5; });
}

/// Median age, in frames, of the map points the last frame's keypoints carry (first observation to now).
double median_age_frames(const HybridUpdater& u) {
  const TrackedFrame& f = u.current_frame();
  std::vector<double> ages;
  for (const MapPointId id : f.map_point) {
    if (id == kNoMapPoint) continue;
    const TimeNs first = u.feature_map().map().point(static_cast<int>(id)).oldest_stamp(f.stamp);
    ages.push_back(to_seconds(f.stamp - first) / kDt);
  }
  if (ages.empty()) return 0.0;
  std::nth_element(ages.begin(), ages.begin() + static_cast<std::ptrdiff_t>(ages.size() / 2), ages.end());
  return ages[ages.size() / 2];
}

// A map point outlives the frame-to-frame track that created it: an inlier keeps it while its LiDAR point lies on
// the point's plane (or has none in the window), and a keypoint at an existing point's projection takes that point
// instead of a new one. Without both, the points the keypoints carry are re-created every couple of frames, and
// every patch is aligned with the previous frame's view (frame-to-frame drift).
TEST(HybridUpdater, MapPointsOutliveTheFrameToFrameTracks) {
  HybridConfig short_lived;
  short_lived.reuse_map_points = false;
  short_lived.carry_without_lidar = false;
  testing::PlaneScene scene_a, scene_b;
  auto persistent = make(scene_a, abundant());
  auto fresh = make(scene_b, abundant(short_lived));
  const auto a = run(*persistent, scene_a, 16, 0.01);
  const auto b = run(*fresh, scene_b, 16, 0.01);
  const double age_a = median_age_frames(*persistent), age_b = median_age_frames(*fresh);
  EXPECT_GE(age_a, 4.0);
  EXPECT_LT(age_b, 0.5 * age_a);
  EXPECT_GT(persistent->last_info().reused + persistent->last_info().carried, 4 * persistent->last_info().created);
  for (std::size_t k = 1; k < a.size(); ++k) EXPECT_LT(a[k].error_m, 0.1 * 0.01) << "frame " << k;
  std::printf("median age %.1f frames (short-lived: %.1f); last frame: carried %d reused %d created %d\n", age_a, age_b,
              persistent->last_info().carried, persistent->last_info().reused, persistent->last_info().created);
}

// The inliers' patches pass the patch-error gate of retrieveFromVisualSparseMap: from frame 6 the left half of the
// image is 1.5x brighter (a light on that side), ORB still matches there (its tests compare intensities), but the
// patches no longer agree with their references under the prior exposure and are left out.
TEST(HybridUpdater, PatchErrorGateDropsPatchesThatDisagreeWithTheirReference) {
  auto brighten_left = [](int k, cv::Mat& image) {
    if (k < 6) return;
    cv::Mat left = image.colRange(0, image.cols / 2);
    left.convertTo(left, -1, 1.5, 0.0);
  };
  HybridConfig inliers;
  inliers.patch_set = "inliers";  // the gate on the inliers' patches (sparse-direct's are gated by retrieve)
  HybridConfig ungated = inliers;
  ungated.patch_error_gate = false;
  vio::VioConfig raw;
  raw.illumination_window_px = 0;  // the normalisation would divide the brighter half out before the gate
  testing::PlaneScene scene_a, scene_b;
  auto gated = make(scene_a, inliers, raw);
  auto all = make(scene_b, ungated, raw);
  const auto a = run(*gated, scene_a, 7, 0.0, false, false, brighten_left);
  const auto b = run(*all, scene_b, 7, 0.0, false, false, brighten_left);
  for (int k = 1; k < 6; ++k) {
    EXPECT_EQ(a[k].stats.get(Column::kSparseMapSize), b[k].stats.get(Column::kSparseMapSize)) << "frame " << k;
  }
  const double kept = a[6].stats.get(Column::kSparseMapSize), ungated_kept = b[6].stats.get(Column::kSparseMapSize);
  EXPECT_GT(kept, 10.0);
  EXPECT_LT(kept, 0.75 * ungated_kept);
  // frames.csv counts the gate's rejections, as sparse-direct's retrieve does.
  EXPECT_GT(a[6].stats.get(Column::kVioPatchesRejected), 0.1 * ungated_kept);
  EXPECT_EQ(b[6].stats.get(Column::kVioPatchesRejected), 0.0);
  EXPECT_EQ(a[3].stats.get(Column::kVioPatchesRejected), 0.0);
  EXPECT_LT(a[6].error_m, 0.01);
  std::printf("patches in the half-brightened frame: %.0f gated, %.0f ungated; error %.4f / %.4f m\n", kept,
              ungated_kept, a[6].error_m, b[6].error_m);
}

// hybrid.fill_from_map: grid cells without an inlier's patch take the sparse-direct candidate found there, so a
// frame has at least as many patches as with the inliers alone, and more once tracks have ended.
// hybrid.cell_choice=oldest: each cell takes the inlier with the oldest map point, so the patches are older.
TEST(HybridUpdater, FillFromMapAndOldestChoiceChangeWhichPatchesAreUsed) {
  HybridConfig inliers = abundant();
  inliers.patch_set = "inliers";  // both options choose among the inliers' patches
  HybridConfig fill = inliers;
  fill.fill_from_map = true;
  HybridConfig oldest = inliers;
  oldest.cell_choice = "oldest";
  testing::PlaneScene scene_a, scene_b, scene_c;
  auto inliers_only = make(scene_a, inliers);
  auto filled = make(scene_b, fill);
  auto old_first = make(scene_c, oldest);
  const int frames = 12;
  const auto a = run(*inliers_only, scene_a, frames, 0.01);
  const auto b = run(*filled, scene_b, frames, 0.01);
  const auto c = run(*old_first, scene_c, frames, 0.01);
  double patches_a = 0.0, patches_b = 0.0, age_a = 0.0, age_c = 0.0;
  for (int k = 1; k < frames; ++k) {
    EXPECT_GE(b[k].stats.get(Column::kSparseMapSize), a[k].stats.get(Column::kSparseMapSize)) << "frame " << k;
    EXPECT_LT(b[k].error_m, 0.1 * 0.01) << "frame " << k;
    EXPECT_LT(c[k].error_m, 0.1 * 0.01) << "frame " << k;
    patches_a += a[k].stats.get(Column::kSparseMapSize);
    patches_b += b[k].stats.get(Column::kSparseMapSize);
    age_a += a[k].stats.get(Column::kPatchAgeS);
    age_c += c[k].stats.get(Column::kPatchAgeS);
  }
  EXPECT_GT(patches_b, patches_a);
  EXPECT_GT(age_c, age_a);
  std::printf("patches per frame %.1f inliers only, %.1f filled; mean patch age %.3f s confidence, %.3f s oldest\n",
              patches_a / (frames - 1), patches_b / (frames - 1), age_a / (frames - 1), age_c / (frames - 1));
  HybridConfig bad;
  bad.cell_choice = "newest";
  EXPECT_THROW(make(scene_a, bad), Error);
}

// hybrid.patch_set=union (the default, issue 26): the update runs on sparse-direct's own candidates, less those
// whose track RANSAC rejected, plus the inliers' patches in the cells they leave empty. So a frame has at least
// as many patches as sparse-direct alone on the same frames (the inliers-only update of the paper's text, fewer),
// and the drift is corrected as well.
TEST(HybridUpdater, UnionUsesAtLeastTheSparseDirectPatches) {
  testing::PlaneScene scene_sd, scene_u, scene_i;
  vio::SparseDirectUpdater sd(scene_sd.sensors(), vio::VioConfig{});
  HybridConfig inliers;
  inliers.patch_set = "inliers";
  auto with_union = make(scene_u);
  auto inliers_only = make(scene_i, inliers);
  const int frames = 12;
  const double drift = 0.01;
  const auto a = run(sd, scene_sd, frames, drift);
  const auto b = run(*with_union, scene_u, frames, drift);
  const auto c = run(*inliers_only, scene_i, frames, drift);
  double patches_sd = 0.0, patches_union = 0.0, patches_inliers = 0.0, validated = 0.0;
  for (int k = 2; k < frames; ++k) {
    EXPECT_LT(b[k].error_m, 0.2 * drift) << "frame " << k;
    EXPECT_EQ(b[k].outcome, UpdateOutcome::kApplied) << "frame " << k;
    patches_sd += a[k].stats.get(Column::kSparseMapSize);
    patches_union += b[k].stats.get(Column::kSparseMapSize);
    patches_inliers += c[k].stats.get(Column::kSparseMapSize);
    validated += b[k].stats.get(Column::kHybridValidated);
    EXPECT_LE(b[k].stats.get(Column::kHybridSdCandidates), b[k].stats.get(Column::kSparseMapSize));
  }
  EXPECT_GE(patches_union, patches_sd);
  EXPECT_LT(patches_inliers, patches_sd);
  EXPECT_GT(validated, 0.1 * patches_union);  // the inliers add their patches beside sparse-direct's
  std::printf("patches per frame: sparse-direct %.1f, union %.1f (validated %.1f), inliers only %.1f\n",
              patches_sd / (frames - 2), patches_union / (frames - 2), validated / (frames - 2),
              patches_inliers / (frames - 2));
  HybridConfig bad;
  bad.patch_set = "all";
  EXPECT_THROW(make(scene_sd, bad), Error);
  bad = HybridConfig{};
  bad.union_cell = "none";
  EXPECT_THROW(make(scene_sd, bad), Error);
}

TEST(HybridUpdater, NegativeReprojectionSigmaIsAConfigError) {
  expect_config_error([](HybridConfig& c) { c.reprojection_sigma_px = -1.0; });
}

TEST(HybridUpdater, DoesNoHarmWithoutUsableImages) {
  testing::PlaneScene scene;
  auto updater = make(scene);
  const auto steps = run(*updater, scene, 8, 0.0, /*garbage=*/true);
  for (const Step& s : steps) {
    EXPECT_LT(s.error_m, 1e-3);
    EXPECT_NE(s.outcome, UpdateOutcome::kApplied);
  }
}

TEST(HybridUpdater, PrepareFirstGivesTheSameResult) {
  testing::PlaneScene scene;
  auto a = make(scene);
  auto b = make(scene);
  const auto sa = run(*a, scene, 5, 0.01, false, false);
  const auto sb = run(*b, scene, 5, 0.01, false, true);
  for (std::size_t k = 0; k < sa.size(); ++k) {
    EXPECT_EQ(sa[k].error_m, sb[k].error_m) << "frame " << k;
    EXPECT_EQ(sa[k].stats.get(Column::kInlierMatches), sb[k].stats.get(Column::kInlierMatches));
  }
}

TEST(HybridUpdater, UnknownFrontendIsAConfigError) {
  testing::PlaneScene scene;
  try {
    make_hybrid_updater("orb_xx", scene.sensors(), vio::VioConfig{}, features::FeaturesConfig{}, HybridConfig{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
  }
  HybridConfig bad;
  bad.lidar_window_px = 2;
  EXPECT_THROW(make_hybrid_updater("orb_hd", scene.sensors(), vio::VioConfig{}, features::FeaturesConfig{}, bad),
               Error);
}

}  // namespace
}  // namespace hylivo::hybrid

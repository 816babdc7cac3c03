#pragma once
// Feature extraction ahead of the camera update, on one background thread.
// Extraction needs only the image, so it can overlap everything else the
// pipeline does: reading and decoding the bag, the LiDAR update, and the
// camera update of the previous image. Images are extracted in the order they
// are pushed; take() hands over the features of one stamp. The features do
// not depend on when or where they were extracted: results are the same with
// the prefetcher as without it.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include <opencv2/core/mat.hpp>

#include <hylivo/common/types.hpp>
#include <hylivo/features/features.hpp>
#include <hylivo/hybrid/frontend.hpp>

namespace hylivo::hybrid {

class FeaturePrefetcher {
 public:
  /// At most this many images are queued, running or waiting to be taken.
  static constexpr std::size_t kMaxAhead = 3;

  /// `frontend` is used by the worker thread while it extracts; the caller
  /// must not use its extract() (match() is free) except through take().
  explicit FeaturePrefetcher(FeatureFrontend& frontend);
  ~FeaturePrefetcher();  ///< finishes the running extraction, drops the rest
  FeaturePrefetcher(const FeaturePrefetcher&) = delete;
  FeaturePrefetcher& operator=(const FeaturePrefetcher&) = delete;

  /// Queues `image` (stamps increasing). Returns false, queueing nothing, if
  /// kMaxAhead images are ahead already or the stamp is not after the last one.
  bool push(TimeNs stamp, const cv::Mat& image);

  /// The features of `stamp` into `out` (swapped in: `out`'s buffers are
  /// recycled) and the extraction time in ms; results of earlier stamps are
  /// dropped. Waits while that image is queued or running. If it was never
  /// pushed, extracts `image` here once the worker is idle. Rethrows an error
  /// of the extraction of this stamp.
  double take(TimeNs stamp, const cv::Mat& image, features::Features& out);

 private:
  struct Job {
    TimeNs stamp = 0;
    cv::Mat image;
    features::Features features;
    double ms = 0.0;
    std::exception_ptr error;
    bool done = false;
  };
  void run();

  FeatureFrontend& frontend_;
  std::mutex mutex_;
  std::condition_variable wake_;  ///< worker: a job was queued or stop
  std::condition_variable done_;  ///< take(): a job finished
  std::deque<Job> jobs_;          ///< in stamp order; the first not done is running or next
  std::deque<features::Features> spare_;  ///< recycled feature buffers
  TimeNs last_stamp_ = 0;
  bool any_pushed_ = false;
  bool stop_ = false;
  std::thread worker_;  ///< last: started after, joined before the members above
};

}  // namespace hylivo::hybrid

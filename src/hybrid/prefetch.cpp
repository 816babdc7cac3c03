#include <hylivo/hybrid/prefetch.hpp>

#include <algorithm>

namespace hylivo::hybrid {

FeaturePrefetcher::FeaturePrefetcher(FeatureFrontend& frontend) : frontend_(frontend), worker_([this] { run(); }) {}

FeaturePrefetcher::~FeaturePrefetcher() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

bool FeaturePrefetcher::push(TimeNs stamp, const cv::Mat& image) {
  {
    const std::lock_guard lock(mutex_);
    if (jobs_.size() >= kMaxAhead || (any_pushed_ && stamp <= last_stamp_)) return false;
    Job& job = jobs_.emplace_back();
    job.stamp = stamp;
    job.image = image;  // shares the pixels; the caller keeps its frame unchanged
    if (!spare_.empty()) {
      std::swap(job.features, spare_.front());
      spare_.pop_front();
    }
    last_stamp_ = stamp;
    any_pushed_ = true;
  }
  wake_.notify_one();
  return true;
}

double FeaturePrefetcher::take(TimeNs stamp, const cv::Mat& image, features::Features& out) {
  std::unique_lock lock(mutex_);
  while (!jobs_.empty() && jobs_.front().stamp < stamp) {
    // An image pushed but never updated (dropped by the caller): wait for it, recycle its buffers.
    done_.wait(lock, [this] { return jobs_.front().done; });
    spare_.push_back(std::move(jobs_.front().features));
    jobs_.pop_front();
  }
  if (!jobs_.empty() && jobs_.front().stamp == stamp) {
    done_.wait(lock, [this] { return jobs_.front().done; });
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    if (job.error) std::rethrow_exception(job.error);
    std::swap(out, job.features);
    const std::lock_guard relock(mutex_);
    spare_.push_back(std::move(job.features));
    return job.ms;
  }
  // Never pushed: extract here, once the worker is not using the front-end.
  done_.wait(lock, [this] { return std::all_of(jobs_.begin(), jobs_.end(), [](const Job& j) { return j.done; }); });
  return frontend_.extract(image, out);
}

void FeaturePrefetcher::run() {
  for (;;) {
    Job* job = nullptr;
    {
      std::unique_lock lock(mutex_);
      const auto pending = [this] {
        return std::find_if(jobs_.begin(), jobs_.end(), [](const Job& j) { return !j.done; });
      };
      wake_.wait(lock, [&] { return stop_ || pending() != jobs_.end(); });
      if (stop_) return;
      job = &*pending();  // deque: references stay valid while other jobs are pushed or popped at the ends
    }
    double ms = 0.0;
    std::exception_ptr error;
    try {
      ms = frontend_.extract(job->image, job->features);
    } catch (...) {
      error = std::current_exception();
    }
    {
      const std::lock_guard lock(mutex_);
      job->ms = ms;
      job->error = error;
      job->done = true;
      job->image.release();
    }
    done_.notify_all();
  }
}

}  // namespace hylivo::hybrid

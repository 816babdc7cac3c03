#include <hylivo/pipeline/map_worker.hpp>

namespace hylivo::pipeline {

MapWorker::MapWorker(const Config& config) : map_(config), thread_([this] { run(); }) {}

MapWorker::~MapWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void MapWorker::add(const RegisteredScan& scan) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return queue_.size() < kDepth || error_ != nullptr; });
  if (error_) std::rethrow_exception(error_);
  Job job;
  if (!spare_.empty()) {
    job = std::move(spare_.back());
    spare_.pop_back();
  }
  lock.unlock();
  job.points.assign(scan.points_world->begin(), scan.points_world->end());
  job.intensity.assign(scan.intensity->begin(), scan.intensity->end());
  job.has_image = scan.image != nullptr;
  job.image = job.has_image ? *scan.image : ImageFrame{};  // the pixels are shared, not copied
  job.scan = scan;
  job.scan.points_world = &job.points;
  job.scan.intensity = &job.intensity;
  lock.lock();
  queue_.push_back(std::move(job));
  changed_.notify_all();
}

void MapWorker::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stop_ and nothing left
    Job job = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    try {
      job.scan.points_world = &job.points;  // the vectors moved with the job
      job.scan.intensity = &job.intensity;
      job.scan.image = job.has_image ? &job.image : nullptr;
      map_.add(job.scan);
      if (callback_) callback_(job.scan.stamp, map_);
    } catch (...) {
      lock.lock();
      error_ = std::current_exception();
      busy_ = false;
      changed_.notify_all();
      continue;
    }
    job.image = ImageFrame{};
    lock.lock();
    spare_.push_back(std::move(job));
    busy_ = false;
    changed_.notify_all();
  }
}

const MapBuilder& MapWorker::finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return (queue_.empty() && !busy_) || error_ != nullptr; });
  if (error_) std::rethrow_exception(error_);
  return map_;
}

}  // namespace hylivo::pipeline

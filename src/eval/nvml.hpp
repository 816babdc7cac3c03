#pragma once
// Minimal run-time binding of NVML (libnvidia-ml.so.1): utilisation and memory
// of GPU 0. No NVIDIA header or library is needed to build.
#include <memory>

namespace hylivo::eval::detail {

class Nvml {
 public:
  /// Loads the library and initialises it; nullptr when absent or failing.
  static std::unique_ptr<Nvml> open();
  ~Nvml();
  Nvml(const Nvml&) = delete;
  Nvml& operator=(const Nvml&) = delete;
  /// GPU utilisation (%) and used memory (MB); false when the query fails.
  bool query(double& util_percent, double& mem_mb) const;

 private:
  Nvml() = default;
  void* lib_ = nullptr;
  void* device_ = nullptr;
  int (*shutdown_)() = nullptr;
  int (*utilization_)(void*, void*) = nullptr;
  int (*memory_)(void*, void*) = nullptr;
};

}  // namespace hylivo::eval::detail

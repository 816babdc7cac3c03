#include "nvml.hpp"

#include <dlfcn.h>

namespace hylivo::eval::detail {
namespace {

struct NvmlUtilization {
  unsigned int gpu;
  unsigned int memory;
};
struct NvmlMemory {
  unsigned long long total;
  unsigned long long free;
  unsigned long long used;
};

template <class Fn>
Fn symbol(void* lib, const char* name) {
  return reinterpret_cast<Fn>(dlsym(lib, name));
}

}  // namespace

std::unique_ptr<Nvml> Nvml::open() {
  void* lib = dlopen("libnvidia-ml.so.1", RTLD_NOW | RTLD_LOCAL);
  if (lib == nullptr) return nullptr;
  std::unique_ptr<Nvml> nvml(new Nvml());
  nvml->lib_ = lib;
  const auto init = symbol<int (*)()>(lib, "nvmlInit_v2");
  const auto handle = symbol<int (*)(unsigned int, void**)>(lib, "nvmlDeviceGetHandleByIndex_v2");
  nvml->shutdown_ = symbol<int (*)()>(lib, "nvmlShutdown");
  nvml->utilization_ = symbol<int (*)(void*, void*)>(lib, "nvmlDeviceGetUtilizationRates");
  nvml->memory_ = symbol<int (*)(void*, void*)>(lib, "nvmlDeviceGetMemoryInfo");
  if (init == nullptr || handle == nullptr || nvml->utilization_ == nullptr || nvml->memory_ == nullptr ||
      init() != 0) {
    nvml->shutdown_ = nullptr;
    return nullptr;
  }
  if (handle(0, &nvml->device_) != 0) return nullptr;
  return nvml;
}

Nvml::~Nvml() {
  if (shutdown_ != nullptr) shutdown_();
  if (lib_ != nullptr) dlclose(lib_);
}

bool Nvml::query(double& util_percent, double& mem_mb) const {
  NvmlUtilization u{};
  NvmlMemory m{};
  if (utilization_(device_, &u) != 0 || memory_(device_, &m) != 0) return false;
  util_percent = u.gpu;
  mem_mb = static_cast<double>(m.used) / (1024.0 * 1024.0);
  return true;
}

}  // namespace hylivo::eval::detail

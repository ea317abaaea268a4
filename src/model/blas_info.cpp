#include <dlfcn.h>
#include <torch/torch.h>

#include <fstream>
#include <string>
#include <thread>

#include "maskctl/model/runtime.hpp"

namespace maskctl::model {

std::string blas_name() {
  // libblas.so.3 is a Debian alternative: read which provider the loaded copy resolves to.
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    if (line.find("libblas.so") == std::string::npos && line.find("libopenblas") == std::string::npos) continue;
    if (line.find("openblas-openmp") != std::string::npos) return "OpenBLAS (openmp)";
    if (line.find("openblas-pthread") != std::string::npos) return "OpenBLAS (pthread)";
    if (line.find("openblas") != std::string::npos) return "OpenBLAS";
    if (line.find("atlas") != std::string::npos) return "ATLAS (slow: install libopenblas0-openmp)";
    if (line.find("blas/libblas") != std::string::npos) return "reference BLAS (slow)";
  }
  return "unknown";
}

std::string configure_runtime(int threads) {
  int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(n);
  return "libtorch " + std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." + std::to_string(TORCH_VERSION_PATCH) + ", BLAS: " + blas_name() + ", " +
         std::to_string(torch::get_num_threads()) + " threads";
}

ScopedThreadCap::ScopedThreadCap(int cap) : saved_(torch::get_num_threads()) {
  if (cap > 0 && cap < saved_) torch::set_num_threads(cap);
}

ScopedThreadCap::~ScopedThreadCap() {
  if (torch::get_num_threads() != saved_) torch::set_num_threads(saved_);
}

}  // namespace maskctl::model

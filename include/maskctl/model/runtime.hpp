#pragma once
// Threads and BLAS for libtorch: libtorch defaults to one thread on a 2-core machine, so the
// CLI sets all cores unless --threads says otherwise, and logs which BLAS it runs with.
#include <string>

namespace maskctl::model {

// Sets intra-op threads (0 = all cores) and returns a line such as
// "libtorch 1.13.1, BLAS: OpenBLAS (openmp), 2 threads".
std::string configure_runtime(int threads);
std::string blas_name();

// Caps intra-op threads for a scope and restores them after: for work made of many tiny
// operations (one prompt's generation) the threads' hand-offs cost more than they save
// (bench/results/model.md measures both). `cap` <= 0 leaves the setting alone.
class ScopedThreadCap {
 public:
  explicit ScopedThreadCap(int cap);
  ~ScopedThreadCap();
  ScopedThreadCap(const ScopedThreadCap&) = delete;
  ScopedThreadCap& operator=(const ScopedThreadCap&) = delete;

 private:
  int saved_ = 0;
};

}  // namespace maskctl::model

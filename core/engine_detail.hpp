#pragma once
/// \file engine_detail.hpp
/// Internal to the engine's sources (engine.cpp, engine_setup.cpp): the
/// number format of its error messages and the thread-count scope of a call.
#include <omp.h>

#include <sstream>
#include <string>

namespace jamlab::core::detail {

/// A number as the engine's error messages print it (6 significant digits).
inline std::string number_text(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

/// Sets the OpenMP thread count for the lifetime of a call and restores it.
class ThreadScope {
 public:
  /// Use `threads` (> 0) until the scope ends; 0 keeps the current count.
  explicit ThreadScope(int threads) : saved_(omp_get_max_threads()) {
    if (threads > 0) omp_set_num_threads(threads);
  }
  ~ThreadScope() { omp_set_num_threads(saved_); }
  ThreadScope(const ThreadScope&) = delete;             ///< not copyable
  ThreadScope& operator=(const ThreadScope&) = delete;  ///< not copyable

 private:
  int saved_;
};

}  // namespace jamlab::core::detail

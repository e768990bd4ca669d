// A lock that may be none: GlRendererOptions::software_driver_lock is null
// on drivers that need no lock between contexts.
#pragma once

#include <mutex>

namespace hairsim {

// Holds *m, or nothing when m is null.
inline std::unique_lock<std::mutex> LockIf(std::mutex* m) {
  return m != nullptr ? std::unique_lock<std::mutex>(*m) : std::unique_lock<std::mutex>();
}

}  // namespace hairsim

// A headless OpenGL 4.5 core context through EGL: the device platform when a
// hardware GPU is enumerated, else Mesa's surfaceless platform (llvmpipe).
// No display, no X. One context per render thread.
#pragma once

#include <memory>
#include <string>

#include "hairsim/sim/status.h"

namespace hairsim {

class EglContext {
 public:
  // Creates a context; "auto" tries a GPU device first, "surfaceless" and
  // "device" force one platform. Returns a status naming what failed.
  static Status Create(const std::string& platform, std::unique_ptr<EglContext>* out);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Binds the context to the calling thread (no surface).
  Status MakeCurrent();
  void Release();
  // "device:<vendor> <renderer>" or "surfaceless:<renderer>".
  const std::string& description() const { return description_; }

 private:
  EglContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string description_;
};

}  // namespace hairsim

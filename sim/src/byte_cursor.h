// A read position in bytes in memory, for the file readers (hair files,
// PLY bodies). Every read checks what is left and reads nothing when too
// little is; values are copied out with memcpy (no alignment needed).
#pragma once

#include <cstdint>
#include <cstring>
#include <string_view>

namespace hairsim {

class Cursor {
 public:
  explicit Cursor(std::string_view bytes) : bytes_(bytes) {}
  size_t left() const { return bytes_.size() - pos_; }

  template <typename T>
  bool Get(T* v) {
    return GetArray(1, v);
  }
  // n values of T into `out` (room for n).
  template <typename T>
  bool GetArray(uint64_t n, T* out) {
    if (n > left() / sizeof(T)) return false;
    if (n > 0) std::memcpy(out, bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return true;
  }
  bool Skip(uint64_t n) {
    if (n > left()) return false;
    pos_ += n;
    return true;
  }

 private:
  std::string_view bytes_;
  size_t pos_ = 0;
};

}  // namespace hairsim

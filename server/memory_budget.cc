#include "memory_budget.h"

#include <utility>

namespace hairsim {

bool MemoryBudget::Change(int64_t delta) {
  std::lock_guard<std::mutex> lock(mu_);
  if (delta > 0 && used_ + delta > limit_) return false;
  used_ += delta;
  return true;
}

int64_t MemoryBudget::used() {
  std::lock_guard<std::mutex> lock(mu_);
  return used_;
}

bool MemoryBudget::Reserve(int64_t bytes, Reservation* out) {
  if (bytes < 0 || !Change(bytes)) return false;
  Reservation r;
  r.budget_ = this;
  r.bytes_ = bytes;
  *out = std::move(r);
  return true;
}

MemoryBudget::Reservation& MemoryBudget::Reservation::operator=(Reservation&& o) noexcept {
  if (this != &o) {
    Release();
    budget_ = o.budget_, bytes_ = o.bytes_;
    o.budget_ = nullptr, o.bytes_ = 0;
  }
  return *this;
}

bool MemoryBudget::Reservation::Resize(int64_t bytes) {
  if (budget_ == nullptr || bytes < 0) return false;
  if (!budget_->Change(bytes - bytes_)) return false;
  bytes_ = bytes;
  return true;
}

void MemoryBudget::Reservation::Release() {
  if (budget_ != nullptr) budget_->Change(-bytes_);
  budget_ = nullptr;
  bytes_ = 0;
}

}  // namespace hairsim

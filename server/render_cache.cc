#include "render_cache.h"

namespace hairsim {

RenderCache::RenderCache(SessionManager* sessions) : sessions_(sessions) {
  sessions_->AddListener(this);
}

RenderCache::~RenderCache() {
  sessions_->RemoveListener(this);
}

std::shared_ptr<RenderCache::Buffers> RenderCache::Get(const SessionEntry& e) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = buffers_.find(e.id);
  if (it != buffers_.end()) return it->second;
  auto buffers = std::make_shared<Buffers>();
  // Kept only for a session still in the table: one removed before this
  // lock was taken has been dropped already and would keep them for good;
  // one removed after it is dropped once the lock is released.
  if (sessions_->Holds(e)) buffers_[e.id] = buffers;
  return buffers;
}

int RenderCache::size() {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(buffers_.size());
}

void RenderCache::SessionRemoved(const std::string& id) {
  std::shared_ptr<Buffers> dropped;  // freed after the lock, unless a render holds it
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = buffers_.find(id);
    if (it == buffers_.end()) return;
    dropped = std::move(it->second);
    buffers_.erase(it);
  }
}

}  // namespace hairsim

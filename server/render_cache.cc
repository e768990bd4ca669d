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

namespace {

template <typename T>
int64_t Bytes(const std::vector<T>& v) {
  return static_cast<int64_t>(v.capacity() * sizeof(T));
}

}  // namespace

void RenderCache::Keep(Buffers* b) {
  const StrandGeometry& g = b->strands;
  const int64_t bytes = Bytes(g.position) + Bytes(g.wetness) + Bytes(g.radius) + Bytes(g.color) +
                        Bytes(b->image.rgba);
  MemoryBudget* budget = sessions_->budget();
  if (budget == nullptr) return;
  if (b->memory.Resize(bytes)) return;
  if (b->memory.bytes() == 0 && bytes > 0 && budget->Reserve(bytes, &b->memory)) return;
  b->memory.Release();
  b->strands = StrandGeometry{};
  b->image = Image{};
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

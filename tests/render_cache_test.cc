// The render buffers kept beside the sessions table: one set per session,
// freed when the session is deleted or reaped, and never kept for a
// session that has already left. Label: unit.
#include "render_cache.h"

#include <gtest/gtest.h>

#include <thread>

namespace hairsim {
namespace {

class RenderCacheTest : public ::testing::Test {
 protected:
  std::shared_ptr<SessionEntry> Create(const std::string& id) {
    GroomDef groom;
    EXPECT_TRUE(GroomPreset("straight-short", 1, &groom).ok());
    groom.wisp_count = 10;
    std::shared_ptr<SessionEntry> e;
    EXPECT_TRUE(sessions_.Create(groom, "straight-short", Environment{}, id, {}, &e).ok());
    return e;
  }

  SessionManager sessions_{"pod-r", SessionLimits{}};
  RenderCache cache_{&sessions_};
};

TEST_F(RenderCacheTest, EachSessionKeepsItsOwnBuffers) {
  auto a = Create("a"), b = Create("b");
  const auto buffers = cache_.Get(*a);
  EXPECT_EQ(cache_.Get(*a), buffers);
  EXPECT_NE(cache_.Get(*b), buffers);
  EXPECT_EQ(cache_.size(), 2);
}

TEST_F(RenderCacheTest, BuffersGoWithADeletedSessionOnceNoRenderHoldsThem) {
  auto a = Create("a");
  std::weak_ptr<RenderCache::Buffers> buffers = cache_.Get(*a);
  EXPECT_FALSE(buffers.expired());  // the cache holds them
  std::shared_ptr<RenderCache::Buffers> in_flight = cache_.Get(*a);
  ASSERT_TRUE(sessions_.Delete(a->Name()).ok());
  EXPECT_EQ(cache_.size(), 0);
  EXPECT_FALSE(buffers.expired());  // the render in flight finishes with them
  in_flight.reset();
  EXPECT_TRUE(buffers.expired());
}

TEST_F(RenderCacheTest, BuffersGoWithAReapedSession) {
  auto a = Create("a");
  std::weak_ptr<RenderCache::Buffers> buffers;
  { buffers = cache_.Get(*a); }
  ASSERT_EQ(cache_.size(), 1);
  a.reset();  // no call holds the session: it may be reaped
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(sessions_.ReapIdle(std::chrono::milliseconds(1)), 1);
  EXPECT_EQ(cache_.size(), 0);
  EXPECT_TRUE(buffers.expired());
}

// A render that found its session before a delete, and asks for buffers
// after it, gets buffers of its own that are not kept.
TEST_F(RenderCacheTest, ASessionThatHasLeftGetsBuffersThatAreNotKept) {
  auto a = Create("a");
  ASSERT_TRUE(sessions_.Delete(a->Name()).ok());
  std::weak_ptr<RenderCache::Buffers> late = cache_.Get(*a);
  EXPECT_TRUE(late.expired());
  EXPECT_EQ(cache_.size(), 0);
  // A new session under the same id is a session of its own.
  auto again = Create("a");
  EXPECT_NE(cache_.Get(*again), nullptr);
  EXPECT_EQ(cache_.size(), 1);
}

}  // namespace
}  // namespace hairsim

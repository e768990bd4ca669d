// The sessions table without gRPC: limits, delete, reaping, and the
// listeners told of sessions that leave. Label: unit.
#include "session_manager.h"

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <thread>

#include "session_store.h"

namespace hairsim {
namespace {

// A small groom: 30 wisps of 16 nodes, 480 nodes a session.
GroomDef SmallGroom() {
  GroomDef groom;
  EXPECT_TRUE(GroomPreset("straight-short", 1, &groom).ok());
  groom.wisp_count = 30;
  groom.nodes_per_skeleton = 16;
  return groom;
}

// The nodes of all sessions stay within the server's limit (its memory):
// past it a create fails, and a delete makes room again.
TEST(SessionManagerTest, NodesOfAllSessionsStayWithinTheServersLimit) {
  SessionLimits limits;
  limits.max_total_nodes = 1000;
  SessionManager sessions("pod-n", limits);
  GroomDef groom;
  ASSERT_TRUE(GroomPreset("straight-short", 1, &groom).ok());
  groom.wisp_count = 30;
  groom.nodes_per_skeleton = 16;  // 480 nodes a session
  std::shared_ptr<SessionEntry> a, b, c;
  ASSERT_TRUE(sessions.Create(groom, "straight-short", Environment{}, "", {}, &a).ok());
  ASSERT_TRUE(sessions.Create(groom, "straight-short", Environment{}, "", {}, &b).ok());
  const Status full = sessions.Create(groom, "straight-short", Environment{}, "", {}, &c);
  EXPECT_EQ(full.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(full.message().find("1440 nodes"), std::string::npos) << full.message();
  EXPECT_EQ(sessions.Count(), 2);
  ASSERT_TRUE(sessions.Delete("sessions/" + a->id).ok());
  EXPECT_TRUE(sessions.Create(groom, "straight-short", Environment{}, "", {}, &c).ok());
}

// Records the ids it is told of.
class Recorder : public SessionListener {
 public:
  void SessionRemoved(const std::string& id) override { removed.push_back(id); }
  std::vector<std::string> removed;
};

TEST(SessionManagerTest, ListenersHearOfDeletedAndReapedSessionsOnly) {
  SessionManager sessions("pod-l", SessionLimits{});
  Recorder recorder;
  sessions.AddListener(&recorder);
  std::shared_ptr<SessionEntry> a, b, kept;
  ASSERT_TRUE(sessions.Create(SmallGroom(), "straight-short", Environment{}, "a", {}, &a).ok());
  ASSERT_TRUE(sessions.Create(SmallGroom(), "straight-short", Environment{}, "b", {}, &b).ok());
  EXPECT_TRUE(sessions.Holds(*a));
  ASSERT_TRUE(sessions.Delete(a->Name()).ok());
  EXPECT_FALSE(sessions.Holds(*a));
  EXPECT_EQ(recorder.removed, std::vector<std::string>{"pod-l.a"});
  // A failed delete tells nobody.
  EXPECT_EQ(sessions.Delete(a->Name()).code(), StatusCode::kNotFound);
  EXPECT_EQ(recorder.removed.size(), 1u);

  // Reaping takes idle sessions that no call holds: b, not `kept`.
  ASSERT_TRUE(sessions.Create(SmallGroom(), "straight-short", Environment{}, "c", {}, &kept).ok());
  const std::string b_name = b->Name();
  b.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(sessions.ReapIdle(std::chrono::milliseconds(1)), 1);
  EXPECT_EQ(recorder.removed, (std::vector<std::string>{"pod-l.a", "pod-l.b"}));
  std::shared_ptr<SessionEntry> gone;
  EXPECT_EQ(sessions.Get(b_name, &gone).code(), StatusCode::kNotFound);
  EXPECT_TRUE(sessions.Holds(*kept));

  // A removed listener hears nothing more.
  sessions.RemoveListener(&recorder);
  ASSERT_TRUE(sessions.Delete(kept->Name()).ok());
  EXPECT_EQ(recorder.removed.size(), 2u);
}

TEST(SessionManagerTest, HoldsTellsASessionFromItsNamesake) {
  SessionManager sessions("pod-h", SessionLimits{});
  std::shared_ptr<SessionEntry> first, second;
  ASSERT_TRUE(
      sessions.Create(SmallGroom(), "straight-short", Environment{}, "same", {}, &first).ok());
  ASSERT_TRUE(sessions.Delete(first->Name()).ok());
  ASSERT_TRUE(
      sessions.Create(SmallGroom(), "straight-short", Environment{}, "same", {}, &second).ok());
  EXPECT_EQ(first->id, second->id);
  EXPECT_FALSE(sessions.Holds(*first));
  EXPECT_TRUE(sessions.Holds(*second));
}

// A save still in flight when its session is deleted (it read `removed`
// before the delete) must not write the file back: the session would
// return after a restart. And a namesake made after the delete is kept.
TEST(SessionManagerTest, ASaveAfterItsSessionsDeleteWritesNothing) {
  char dir[] = "/tmp/hairsim-store-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  std::unique_ptr<SessionStore> store;
  ASSERT_TRUE(SessionStore::Open(dir, &store).ok());
  SessionManager sessions("pod-s", SessionLimits{});
  store->Attach(&sessions);
  const std::string path = std::string(dir) + "/pod-s.gone.session";
  auto exists = [](const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0;
  };
  std::shared_ptr<SessionEntry> e, again;
  ASSERT_TRUE(sessions.Create(SmallGroom(), "straight-short", Environment{}, "gone", {}, &e).ok());
  ASSERT_TRUE(store->Save(*e).ok());
  EXPECT_TRUE(exists(path));
  ASSERT_TRUE(sessions.Delete(e->Name()).ok());
  EXPECT_FALSE(exists(path));
  EXPECT_TRUE(store->Save(*e).ok());  // the late save
  EXPECT_FALSE(exists(path)) << "a deleted session's file came back";
  ASSERT_TRUE(
      sessions.Create(SmallGroom(), "straight-short", Environment{}, "gone", {}, &again).ok());
  ASSERT_TRUE(store->Save(*again).ok());
  EXPECT_TRUE(store->Save(*e).ok());  // the old one's late save leaves the namesake's file
  EXPECT_TRUE(exists(path));
  store.reset();
  std::system((std::string("rm -rf ") + dir).c_str());
}

}  // namespace
}  // namespace hairsim

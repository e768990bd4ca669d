// Sessions kept on disk (hairsimd --state-dir), so that they come back
// when the server starts again on the same directory: same name, same
// tenant, the same bits. A session is one file, DIR/{id}.session: a small
// header (id, tenant, preset), its snapshot (snapshot.h) and a checksum.
// Writes are crash-safe: a temporary file, fsync, rename over the old one,
// fsync of the directory; so after a crash a file is the old session or
// the new one, never a torn mix. A file that fails its checks at start-up
// is moved to DIR/rejected/ with a log line, and the others still load.
// The store listens to the session table: a session deleted or reaped
// loses its file.
#pragma once

#include <array>
#include <functional>
#include <mutex>
#include <string>

#include "session_manager.h"

namespace hairsim {

class SessionStore final : public SessionListener {
 public:
  // Creates `dir` (and its rejected/) if need be; the message names it.
  static Status Open(const std::string& dir, std::unique_ptr<SessionStore>* out);
  ~SessionStore() override;

  // Writes session `e` (its state as it is now: call with e.mu held); a
  // session already removed is not written (its file would outlive it).
  Status Save(const SessionEntry& e);
  // Every stored session, each handed to `restore` (id, tenant, preset,
  // model, state); files that fail their checks are moved aside, and
  // `log` gets a line for each. Returns how many were restored.
  int LoadAll(const std::function<Status(const std::string& id, const std::string& tenant,
                                         const std::string& preset, HairModel model,
                                         HairState state)>& restore,
              const std::function<void(const std::string&)>& log);

  void SessionRemoved(const std::string& id) override;
  // Listens to `sessions` for sessions that leave (it must outlive the store).
  void Attach(SessionManager* sessions);

 private:
  explicit SessionStore(std::string dir) : dir_(std::move(dir)) {}
  std::string PathOf(const std::string& id) const { return dir_ + "/" + id + ".session"; }
  // A save and the removal of one id's file take the same lock (striped
  // by id), and a removal follows SessionEntry::removed being set: a save
  // either sees the session removed and writes nothing, or writes before
  // the file is removed.
  std::mutex& LockOf(const std::string& id) {
    return id_locks_[std::hash<std::string>{}(id) % id_locks_.size()];
  }
  std::array<std::mutex, 16> id_locks_;
  std::string dir_;
  SessionManager* sessions_ = nullptr;
};

}  // namespace hairsim

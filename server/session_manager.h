// Sessions of one server: create, find, list, delete, idle reaping. Knows
// nothing of gRPC; returns hairsim::Status. One lock for the table, one per
// session, so sessions step and render concurrently.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/step.h"

namespace hairsim {

struct SessionEntry {
  std::string id;          // "{pod}.{suffix}"
  std::string request_id;  // idempotency key it was created with, if any
  std::string preset;
  HairModel model;
  HairState state;
  std::unique_ptr<StepWorkspace> workspace;
  std::mutex mu;  // held while the session is read or changed
  std::chrono::steady_clock::time_point last_used;
  std::string Name() const { return "sessions/" + id; }
};

struct SessionLimits {
  int max_sessions = 64;
  int step_threads = 1;      // threads each session steps with
  int max_nodes = 400000;    // per session (wisps * nodes per skeleton)
  int max_strands = 200000;  // per session (wisps * strands per wisp): bounds render memory
  // Nodes of all sessions together: a session holds ~1.2 KB a node (model,
  // state, step scratch) besides its touching pairs, so 2M is ~2.4 GB.
  int64_t max_total_nodes = 2000000;
};

// Told when a session leaves the table (deleted or reaped), so that data
// kept beside the table per session (the service's render buffers) goes
// with it. Called after the table's lock is released.
class SessionListener {
 public:
  virtual ~SessionListener() = default;
  virtual void SessionRemoved(const std::string& id) = 0;
};

class SessionManager {
 public:
  SessionManager(std::string pod, SessionLimits limits);

  // Creates a session from a groom; `client_id` (optional) must match
  // [a-z0-9-]{1,40}. A repeated non-empty request_id returns the first session.
  Status Create(const GroomDef& groom, const std::string& preset, const Environment& env,
                const std::string& client_id, const std::string& request_id,
                std::shared_ptr<SessionEntry>* out);
  // Adds a session restored from a snapshot.
  Status Import(HairModel model, HairState state, const std::string& client_id,
                std::shared_ptr<SessionEntry>* out);
  // `name` is "sessions/{id}".
  Status Get(const std::string& name, std::shared_ptr<SessionEntry>* out);
  Status Delete(const std::string& name);
  // Sessions with id > after, in id order, at most `limit`; *more when others follow.
  std::vector<std::shared_ptr<SessionEntry>> List(const std::string& after, int limit, bool* more);
  // Deletes sessions idle for longer than `idle`; returns how many.
  int ReapIdle(std::chrono::steady_clock::duration idle);
  int Count();
  // Whether `e` is still in the table (neither deleted nor reaped).
  bool Holds(const SessionEntry& e);
  const std::string& pod() const { return pod_; }

  // Listeners are told of every session that leaves after they are added;
  // RemoveListener waits for a call to `l` in progress.
  void AddListener(SessionListener* l);
  void RemoveListener(SessionListener* l);

 private:
  Status NewId(const std::string& client_id, std::string* id);
  Status CheckSize(int wisps, int nodes, int strands) const;
  Status Add(std::shared_ptr<SessionEntry> entry);
  void TellRemoved(const std::vector<std::string>& ids);

  const std::string pod_;
  const SessionLimits limits_;
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<SessionEntry>> sessions_;
  std::map<std::string, std::string> by_request_;  // request_id -> session id
  std::mt19937_64 rng_;
  std::mutex listeners_mu_;  // held while listeners are told, never with mu_
  std::vector<SessionListener*> listeners_;
};

}  // namespace hairsim

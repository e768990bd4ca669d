// Sessions of one server: create, find, list, delete, idle reaping. Knows
// nothing of gRPC; returns hairsim::Status. One lock for the table, one per
// session, so sessions step and render concurrently.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/step.h"
#include "memory_budget.h"

namespace hairsim {

// What GetSession and ListSessions tell of a session's state.
struct SessionSummary {
  double time = 0;  // simulated, s
  int64_t steps = 0;
  int bonds = 0;
  double mean_wetness = 0, mean_fixative = 0;
  Environment env;
};
SessionSummary Summarize(const HairModel& model, const HairState& state);

struct SessionEntry {
  std::string id;                    // "{pod}.{suffix}"
  std::string tenant;                // who made it ("" without tenants); only it sees it
  std::string request_key;           // "{scope}\n{request_id}" it was made with, if any
  uint64_t request_fingerprint = 0;  // of the request that key came with
  std::string preset;
  HairModel model;  // not changed after the session is made: read without `mu`
  HairState state;
  std::unique_ptr<StepWorkspace> workspace;
  std::mutex mu;  // held while the state is read or changed
  std::chrono::steady_clock::time_point last_used;
  // Set when the session leaves the table (deleted or reaped): calls still
  // running on it (a stream, a long step) end at their next check.
  std::atomic<bool> removed{false};
  // When its state was last written to the state dir, and whether it has
  // changed since (a save put off to at most one every kSaveEvery), with
  // `mu` held.
  std::chrono::steady_clock::time_point saved_at;
  bool unsaved = false;
  // Written to the state dir (false: a batch job's own session, which
  // its job's record brings back).
  bool persistent = true;
  // A StreamFrames call runs the session's clock: one at a time.
  std::atomic<bool> streaming{false};
  // What it holds of the server's memory budget: its model and state, and
  // its workspace's scratch as last measured.
  MemoryBudget::Reservation memory;
  // Before a step (with `mu` held): room for the scratch to grow, by half
  // what it holds (kScratchBytesPerNode a node before the first step);
  // false when the budget cannot hold it.
  bool ReserveForStep();
  // After a step (with `mu` held): the reservation follows the scratch,
  // and scratch the budget cannot hold is given back.
  void KeepScratchWithinBudget();
  std::string Name() const { return "sessions/" + id; }

  // The summary of the state, published (with `mu` held) after each change
  // and read under its own lock alone, so listing never waits for a step.
  void Publish() {
    SessionSummary s = Summarize(model, state);
    std::lock_guard<std::mutex> lock(summary_mu_);
    summary_ = std::move(s);
  }
  SessionSummary summary() const {
    std::lock_guard<std::mutex> lock(summary_mu_);
    return summary_;
  }

 private:
  mutable std::mutex summary_mu_;
  SessionSummary summary_;
};

struct SessionLimits {
  int max_sessions = 64;
  int step_threads = 1;    // threads each session steps with
  int max_nodes = 400000;  // per session (wisps * nodes per skeleton)
  // Per session (wisps * (strands + children) per wisp): bounds render memory.
  int max_strands = 200000;
  // Per session from a hair file: its strands kept point by point (wisps x
  // strands per wisp x nodes, 12 bytes each in the model and a snapshot).
  int64_t max_imported_points = 4000000;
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

// Who calls: a tenant and its quota of sessions (a server without
// tenants: "" and no quota).
struct Caller {
  std::string tenant;
  int quota = 1 << 30;
};

class SessionManager {
 public:
  // `budget` (may be null: no budget) must outlive the manager.
  SessionManager(std::string pod, SessionLimits limits, MemoryBudget* budget = nullptr);
  MemoryBudget* budget() const { return budget_; }

  // An idempotency key: a client's request_id ([A-Za-z0-9._~-]{1,64}),
  // scoped to `scope` (the caller), and a fingerprint of the request it
  // came with. A repeated key returns the first session; a repeated key
  // with another fingerprint is refused (ALREADY_EXISTS).
  struct RequestKey {
    std::string scope, request_id;
    uint64_t fingerprint = 0;
  };
  // Creates a session from a groom; `client_id` (optional) must match
  // [a-z0-9-]{1,40}.
  // `material`: the model's (its hair interaction among it).
  Status Create(const GroomDef& groom, const std::string& preset, const Environment& env,
                const std::string& client_id, const RequestKey& key,
                std::shared_ptr<SessionEntry>* out, const Caller& caller = {},
                const MaterialDef& material = MaterialDef{});
  // A session outside the table, for a batch job: built and checked as
  // Create's, and held in the memory budget, but found, listed and reaped
  // by no one (so no call but its job's touches it). Its id is `id`.
  Status CreateDetached(const GroomDef& groom, const std::string& preset, const Environment& env,
                        const MaterialDef& material, const std::string& id, const Caller& caller,
                        std::shared_ptr<SessionEntry>* out);
  // Whether a groom is within one session's limits (nodes, strands, points).
  Status CheckSize(const GroomDef& groom) const;
  // Whether a session of this groom would fit the limits now (per session,
  // and the nodes of all sessions together), before anything is built.
  Status CheckFits(const GroomDef& groom, const Caller& caller = {});
  // Puts back a session the state dir kept, under its own id and tenant.
  Status Restore(const std::string& id, const std::string& tenant, const std::string& preset,
                 HairModel model, HairState state);
  // Adds a session restored from a snapshot.
  Status Import(HairModel model, HairState state, const std::string& client_id,
                std::shared_ptr<SessionEntry>* out, const Caller& caller = {});
  // `name` is "sessions/{id}", of `tenant`: another tenant's session is
  // NOT_FOUND, as one that does not exist (never PERMISSION_DENIED, which
  // would tell that it does). Messages quote at most kEchoedNameChars of it.
  Status Get(const std::string& name, std::shared_ptr<SessionEntry>* out,
             const std::string& tenant = "");
  static constexpr size_t kEchoedNameChars = 96;
  Status Delete(const std::string& name, const std::string& tenant = "");
  // Sessions of `tenant` with id > after, in id order, at most `limit`;
  // *more when others of its follow.
  std::vector<std::shared_ptr<SessionEntry>> List(const std::string& after, int limit, bool* more,
                                                  const std::string& tenant = "");
  // Deletes sessions idle for longer than `idle`; returns how many.
  int ReapIdle(std::chrono::steady_clock::duration idle);
  // Every session in the table, in id order.
  std::vector<std::shared_ptr<SessionEntry>> All();
  int Count();
  // Sessions and nodes of each tenant.
  std::map<std::string, std::pair<int, int64_t>> CountByTenant();
  // Whether `e` is still in the table (neither deleted nor reaped).
  bool Holds(const SessionEntry& e);
  const std::string& pod() const { return pod_; }

  // Listeners are told of every session that leaves after they are added;
  // RemoveListener waits for a call to `l` in progress.
  void AddListener(SessionListener* l);
  void RemoveListener(SessionListener* l);

 private:
  Status NewId(const std::string& client_id, const std::string& tenant, std::string* id);
  // A session's model and rest state from a groom, outside any lock.
  static Status Build(const GroomDef& groom, const std::string& preset, const Environment& env,
                      const MaterialDef& material, SessionEntry* e);
  // mu_ held; bytes: the session's model and state (SessionBytes)
  Status CheckTotal(int64_t nodes, int64_t bytes, const Caller& caller) const;
  // The groom and environment valid and the groom within one session's size.
  Status CheckDefs(const GroomDef& groom, const Environment& env) const;
  // Gives a built session its share of the memory budget, its workspace
  // and its first summary; false (nothing held) when the budget is full.
  bool Admit(SessionEntry* e);
  // The session an idempotency key made, if any (mu_ held): *out set and
  // OK, or ALREADY_EXISTS for another fingerprint; OK with *out null when
  // the key is new.
  Status FindRequest(const RequestKey& key, std::shared_ptr<SessionEntry>* out);
  Status Add(std::shared_ptr<SessionEntry> entry, const Caller& caller);
  void Remove(std::map<std::string, std::shared_ptr<SessionEntry>>::iterator it);  // mu_ held
  void TellRemoved(const std::vector<std::string>& ids);

  const std::string pod_;
  const SessionLimits limits_;
  MemoryBudget* const budget_;
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<SessionEntry>> sessions_;
  // "{scope}\n{request_id}" -> session id
  std::map<std::string, std::string> by_request_;
  std::mutex listeners_mu_;  // held while listeners are told, never with mu_
  std::vector<SessionListener*> listeners_;
};

}  // namespace hairsim

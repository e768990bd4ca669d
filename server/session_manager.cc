#include "session_manager.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>

#include "hairsim/sim/groom_import.h"
#include "hairsim/sim/head_mesh.h"
#include "names.h"

namespace hairsim {
namespace {

// SessionBytes of a groom before its model is built, and of a model.
int64_t GroomBytes(const GroomDef& g) {
  const int64_t wisps = g.wisp_count;
  return SessionBytes(wisps * g.nodes_per_skeleton,
                      wisps * (g.strands_per_wisp + g.children_per_wisp));
}
int64_t ModelBytes(const HairModel& m) {
  return SessionBytes(m.NodeCount(), static_cast<int64_t>(m.nwisp) * (m.nstrand + m.nchild));
}

}  // namespace

SessionSummary Summarize(const HairModel& model, const HairState& state) {
  SessionSummary s;
  s.time = state.time;
  s.steps = state.steps;
  s.bonds = static_cast<int>(state.bonds.size());
  double f = 0, g = 0;
  for (int n = 0; n < model.NodeCount(); ++n) f += state.wetness[n], g += state.fixative[n];
  s.mean_wetness = f / std::max(1, model.NodeCount());
  s.mean_fixative = g / std::max(1, model.NodeCount());
  s.env = state.env;
  return s;
}

SessionManager::SessionManager(std::string pod, SessionLimits limits, MemoryBudget* budget)
    : pod_(std::move(pod)), limits_(limits), budget_(budget) {}

bool SessionEntry::ReserveForStep() {
  if (memory.bytes() == 0) return true;  // no budget
  const int64_t nodes = model.NodeCount();
  const int64_t scratch = static_cast<int64_t>(workspace->ScratchBytes());
  const int64_t want =
      ModelBytes(model) + std::max(scratch + scratch / 2, nodes * kScratchBytesPerNode);
  return memory.bytes() >= want || memory.Resize(want);
}

void SessionEntry::KeepScratchWithinBudget() {
  if (memory.bytes() == 0) return;  // no budget
  const int64_t base = ModelBytes(model);
  if (memory.Resize(base + static_cast<int64_t>(workspace->ScratchBytes()))) return;
  workspace->Trim();
  memory.Resize(base + static_cast<int64_t>(workspace->ScratchBytes()));  // shrinks: fits
}

namespace {

std::string Megabytes(int64_t bytes) {
  return std::to_string((bytes + (1 << 19)) >> 20) + " MB";
}

}  // namespace

namespace {

bool ValidRequestId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '~' ||
          c == '-'))
      return false;
  return true;
}

}  // namespace

Status SessionManager::NewId(const std::string& client_id, const std::string& tenant,
                             std::string* id) {
  return NewResourceId(
      pod_, "session", client_id, tenant,
      [&](const std::string& i) { return sessions_.count(i) > 0; }, id);
}

Status SessionManager::CheckTotal(int64_t nodes, int64_t bytes, const Caller& caller) const {
  if (static_cast<int>(sessions_.size()) >= limits_.max_sessions)
    return {StatusCode::kResourceExhausted,
            "sessions: the server holds its maximum of " + std::to_string(limits_.max_sessions)};
  int held = 0;
  for (const auto& [id, other] : sessions_) held += other->tenant == caller.tenant;
  if (held >= caller.quota)
    return {StatusCode::kResourceExhausted, "sessions: tenant " + caller.tenant +
                                                " holds its quota of " +
                                                std::to_string(caller.quota) + " sessions"};
  for (const auto& [id, other] : sessions_) nodes += other->model.NodeCount();
  if (nodes > limits_.max_total_nodes)
    return {StatusCode::kResourceExhausted,
            "sessions: with this one the server's sessions would hold " + std::to_string(nodes) +
                " nodes, over its limit of " + std::to_string(limits_.max_total_nodes)};
  if (budget_ != nullptr && budget_->used() + bytes > budget_->limit())
    return {StatusCode::kResourceExhausted,
            "sessions: this session's ~" + Megabytes(bytes) + " do not fit the server's memory (" +
                Megabytes(budget_->used()) + " of " + Megabytes(budget_->limit()) + " in use)"};
  return Status::Ok();
}

Status SessionManager::CheckFits(const GroomDef& g, const Caller& caller) {
  if (Status s = CheckSize(g); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  return CheckTotal(static_cast<int64_t>(g.wisp_count) * g.nodes_per_skeleton, GroomBytes(g),
                    caller);
}

Status SessionManager::Add(std::shared_ptr<SessionEntry> e, const Caller& caller) {
  if (Status s = CheckTotal(e->model.NodeCount(), ModelBytes(e->model), caller); !s.ok()) return s;
  e->tenant = caller.tenant;
  if (!Admit(e.get()))
    return {StatusCode::kResourceExhausted, "sessions: the server's memory budget is in use"};
  sessions_[e->id] = std::move(e);
  return Status::Ok();
}

bool SessionManager::Admit(SessionEntry* e) {
  if (budget_ != nullptr && !budget_->Reserve(ModelBytes(e->model), &e->memory)) return false;
  e->workspace = std::make_unique<StepWorkspace>(limits_.step_threads);
  e->last_used = std::chrono::steady_clock::now();
  e->Publish();
  return true;
}

Status SessionManager::CheckDefs(const GroomDef& groom, const Environment& env) const {
  if (Status s = ValidateGroomDef(groom); !s.ok()) return s;
  if (Status s = CheckSize(groom); !s.ok()) return s;
  return ValidateEnvironment(env);
}

void SessionManager::Remove(std::map<std::string, std::shared_ptr<SessionEntry>>::iterator it) {
  it->second->removed = true;
  if (!it->second->request_key.empty()) by_request_.erase(it->second->request_key);
  sessions_.erase(it);
}

Status SessionManager::FindRequest(const RequestKey& key, std::shared_ptr<SessionEntry>* out) {
  *out = nullptr;
  if (key.request_id.empty()) return Status::Ok();
  auto it = by_request_.find(key.scope + "\n" + key.request_id);
  if (it == by_request_.end()) return Status::Ok();
  auto s = sessions_.find(it->second);
  if (s == sessions_.end()) return Status::Ok();
  if (s->second->request_fingerprint != key.fingerprint)
    return {StatusCode::kAlreadyExists,
            "request_id: already used by a different request (for " + s->second->Name() + ")"};
  *out = s->second;
  return Status::Ok();
}

Status SessionManager::Create(const GroomDef& groom, const std::string& preset,
                              const Environment& env, const std::string& client_id,
                              const RequestKey& key, std::shared_ptr<SessionEntry>* out,
                              const Caller& caller, const MaterialDef& material) {
  if (!key.request_id.empty() && !ValidRequestId(key.request_id))
    return InvalidArgument("request_id: must match [A-Za-z0-9._~-]{1,64}");
  if (Status s = CheckDefs(groom, env); !s.ok()) return s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (Status s = FindRequest(key, out); !s.ok() || *out) return s;
    if (Status s = CheckTotal(static_cast<int64_t>(groom.wisp_count) * groom.nodes_per_skeleton,
                              GroomBytes(groom), caller);
        !s.ok())
      return s;
  }
  // Build outside the table lock: building the model is the slow part of a
  // create, and every other call needs the table.
  auto e = std::make_shared<SessionEntry>();
  if (Status s = Build(groom, preset, env, material, e.get()); !s.ok()) return s;
  if (!key.request_id.empty()) e->request_key = key.scope + "\n" + key.request_id;
  e->request_fingerprint = key.fingerprint;
  std::lock_guard<std::mutex> lock(mu_);
  // A concurrent retry may have won.
  if (Status s = FindRequest(key, out); !s.ok() || *out) return s;
  if (Status s = NewId(client_id, caller.tenant, &e->id); !s.ok()) return s;
  if (Status s = Add(e, caller); !s.ok()) return s;
  if (!e->request_key.empty()) by_request_[e->request_key] = e->id;
  *out = e;
  return Status::Ok();
}

Status SessionManager::Build(const GroomDef& groom, const std::string& preset,
                             const Environment& env, const MaterialDef& material, SessionEntry* e) {
  // Hair grows on a mesh head when there is one, else hair from a file on
  // the head fitted to its roots.
  const BodyDef body = groom.head_mesh != nullptr  ? BodyForHeadMesh(groom.head_mesh)
                       : groom.imported != nullptr ? groom.imported->body
                                                   : BodyDef{};
  // A file's hair has its own fibres (ImportReport::fibre_radius).
  MaterialDef m = material;
  if (groom.imported != nullptr && groom.imported->report.fibre_radius > 0.0)
    m.strand_radius = groom.imported->report.fibre_radius;
  if (Status s = BuildModel(groom, m, body, &e->model); !s.ok()) return s;
  e->state = MakeRestState(e->model);
  e->state.env = env;
  e->preset = preset;
  return Status::Ok();
}

Status SessionManager::CreateDetached(const GroomDef& groom, const std::string& preset,
                                      const Environment& env, const MaterialDef& material,
                                      const std::string& id, const Caller& caller,
                                      std::shared_ptr<SessionEntry>* out) {
  if (Status s = CheckDefs(groom, env); !s.ok()) return s;
  auto e = std::make_shared<SessionEntry>();
  if (Status s = Build(groom, preset, env, material, e.get()); !s.ok()) return s;
  e->id = id;
  e->tenant = caller.tenant;
  e->persistent = false;
  if (!Admit(e.get()))
    return {StatusCode::kResourceExhausted,
            "sessions: the server's memory budget has no room for this groom now; retry"};
  *out = std::move(e);
  return Status::Ok();
}

Status SessionManager::CheckSize(const GroomDef& g) const {
  const int64_t wisps = g.wisp_count, nodes = g.nodes_per_skeleton, strands = g.strands_per_wisp;
  const int64_t drawn = strands + g.children_per_wisp;
  if (wisps * nodes > limits_.max_nodes)
    return {StatusCode::kResourceExhausted,
            "groom: wisp_count * nodes_per_skeleton exceeds " + std::to_string(limits_.max_nodes)};
  if (wisps * drawn > limits_.max_strands)
    return {StatusCode::kResourceExhausted,
            "groom: wisp_count * (strands_per_wisp + children_per_wisp) exceeds " +
                std::to_string(limits_.max_strands)};
  if (g.imported != nullptr)
    if (Status s = CheckImportedPoints(wisps, strands, nodes, limits_.max_imported_points); !s.ok())
      return {s.code(), "groom.file: " + s.message()};
  return Status::Ok();
}

Status SessionManager::Import(HairModel model, HairState state, const std::string& client_id,
                              std::shared_ptr<SessionEntry>* out, const Caller& caller) {
  if (Status s = CheckSize(model.groom); !s.ok()) return s;
  auto e = std::make_shared<SessionEntry>();
  e->model = std::move(model);
  e->state = std::move(state);
  e->preset = "snapshot";
  std::lock_guard<std::mutex> lock(mu_);
  if (Status s = NewId(client_id, caller.tenant, &e->id); !s.ok()) return s;
  if (Status s = Add(e, caller); !s.ok()) return s;
  *out = e;
  return Status::Ok();
}

Status SessionManager::Restore(const std::string& id, const std::string& tenant,
                               const std::string& preset, HairModel model, HairState state) {
  const size_t dot = id.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == id.size() || id.size() > 200 ||
      id.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789.-") != std::string::npos)
    return InvalidArgument("id: not a session id: " + Echo(id));
  if (Status s = CheckSize(model.groom); !s.ok()) return s;
  auto e = std::make_shared<SessionEntry>();
  e->id = id;
  e->model = std::move(model);
  e->state = std::move(state);
  e->preset = preset;
  std::lock_guard<std::mutex> lock(mu_);
  if (sessions_.count(id)) return {StatusCode::kAlreadyExists, "id: sessions/" + id + " exists"};
  return Add(e, Caller{tenant});
}

Status SessionManager::Get(const std::string& name, std::shared_ptr<SessionEntry>* out,
                           const std::string& tenant) {
  static const std::string kPrefix = "sessions/";
  if (name.compare(0, kPrefix.size(), kPrefix) != 0 || name.size() == kPrefix.size())
    return InvalidArgument("name: must be sessions/{id}, got " + Echo(name, kEchoedNameChars));
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(name.substr(kPrefix.size()));
  if (it == sessions_.end() || it->second->tenant != tenant)
    return {StatusCode::kNotFound, "name: no session " + Echo(name, kEchoedNameChars)};
  it->second->last_used = std::chrono::steady_clock::now();
  *out = it->second;
  return Status::Ok();
}

Status SessionManager::Delete(const std::string& name, const std::string& tenant) {
  std::shared_ptr<SessionEntry> e;
  if (Status s = Get(name, &e, tenant); !s.ok()) return s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = sessions_.find(e->id);
    if (it == sessions_.end() || it->second != e)  // a concurrent delete won
      return {StatusCode::kNotFound, "name: no session " + Echo(name, kEchoedNameChars)};
    Remove(it);
  }
  TellRemoved({e->id});
  return Status::Ok();
}

std::vector<std::shared_ptr<SessionEntry>> SessionManager::List(const std::string& after, int limit,
                                                                bool* more,
                                                                const std::string& tenant) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<SessionEntry>> out;
  auto it = after.empty() ? sessions_.begin() : sessions_.upper_bound(after);
  for (; it != sessions_.end() && static_cast<int>(out.size()) < limit; ++it)
    if (it->second->tenant == tenant) out.push_back(it->second);
  while (it != sessions_.end() && it->second->tenant != tenant) ++it;
  *more = it != sessions_.end();
  return out;
}

int SessionManager::ReapIdle(std::chrono::steady_clock::duration idle) {
  const auto now = std::chrono::steady_clock::now();
  std::vector<std::string> reaped;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = sessions_.begin(); it != sessions_.end();) {
      // use_count 1: only the table holds it, no call is using it.
      if (now - it->second->last_used > idle && it->second.use_count() == 1) {
        reaped.push_back(it->first);
        Remove(it++);
      } else {
        ++it;
      }
    }
  }
  TellRemoved(reaped);
  return static_cast<int>(reaped.size());
}

std::vector<std::shared_ptr<SessionEntry>> SessionManager::All() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<SessionEntry>> out;
  out.reserve(sessions_.size());
  for (const auto& [id, e] : sessions_) out.push_back(e);
  return out;
}

std::map<std::string, std::pair<int, int64_t>> SessionManager::CountByTenant() {
  std::lock_guard<std::mutex> lock(mu_);
  std::map<std::string, std::pair<int, int64_t>> out;
  for (const auto& [id, e] : sessions_) {
    auto& c = out[e->tenant];
    ++c.first;
    c.second += e->model.NodeCount();
  }
  return out;
}

int SessionManager::Count() {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(sessions_.size());
}

bool SessionManager::Holds(const SessionEntry& e) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(e.id);
  return it != sessions_.end() && it->second.get() == &e;
}

void SessionManager::AddListener(SessionListener* l) {
  std::lock_guard<std::mutex> lock(listeners_mu_);
  listeners_.push_back(l);
}

void SessionManager::RemoveListener(SessionListener* l) {
  std::lock_guard<std::mutex> lock(listeners_mu_);
  listeners_.erase(std::remove(listeners_.begin(), listeners_.end(), l), listeners_.end());
}

void SessionManager::TellRemoved(const std::vector<std::string>& ids) {
  if (ids.empty()) return;
  std::lock_guard<std::mutex> lock(listeners_mu_);
  for (SessionListener* l : listeners_)
    for (const std::string& id : ids) l->SessionRemoved(id);
}

}  // namespace hairsim

#include "session_manager.h"

#include <algorithm>
#include <cctype>

namespace hairsim {

SessionManager::SessionManager(std::string pod, SessionLimits limits)
    : pod_(std::move(pod)), limits_(limits), rng_(std::random_device{}()) {}

static bool ValidClientId(const std::string& id) {
  if (id.empty() || id.size() > 40) return false;
  for (char c : id)
    if (!(std::islower(static_cast<unsigned char>(c)) ||
          std::isdigit(static_cast<unsigned char>(c)) || c == '-'))
      return false;
  return true;
}

Status SessionManager::NewId(const std::string& client_id, std::string* id) {
  if (!client_id.empty()) {
    if (!ValidClientId(client_id)) return InvalidArgument("session_id: must match [a-z0-9-]{1,40}");
    *id = pod_ + "." + client_id;
    if (sessions_.count(*id))
      return {StatusCode::kAlreadyExists, "session_id: sessions/" + *id + " exists"};
    return Status::Ok();
  }
  do {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(rng_()));
    *id = pod_ + "." + std::string(buf, 12);
  } while (sessions_.count(*id));
  return Status::Ok();
}

Status SessionManager::Add(std::shared_ptr<SessionEntry> e) {
  if (static_cast<int>(sessions_.size()) >= limits_.max_sessions)
    return {StatusCode::kResourceExhausted,
            "sessions: the server holds its maximum of " + std::to_string(limits_.max_sessions)};
  int64_t nodes = e->model.NodeCount();
  for (const auto& [id, other] : sessions_) nodes += other->model.NodeCount();
  if (nodes > limits_.max_total_nodes)
    return {StatusCode::kResourceExhausted,
            "sessions: with this one the server's sessions would hold " + std::to_string(nodes) +
                " nodes, over its limit of " + std::to_string(limits_.max_total_nodes)};
  e->workspace = std::make_unique<StepWorkspace>(limits_.step_threads);
  e->last_used = std::chrono::steady_clock::now();
  sessions_[e->id] = std::move(e);
  return Status::Ok();
}

Status SessionManager::Create(const GroomDef& groom, const std::string& preset,
                              const Environment& env, const std::string& client_id,
                              const std::string& request_id, std::shared_ptr<SessionEntry>* out) {
  if (Status s = ValidateGroomDef(groom); !s.ok()) return s;
  if (Status s = CheckSize(groom.wisp_count, groom.nodes_per_skeleton, groom.strands_per_wisp);
      !s.ok())
    return s;
  if (Status s = ValidateEnvironment(env); !s.ok()) return s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!request_id.empty()) {
      auto it = by_request_.find(request_id);
      if (it != by_request_.end() && sessions_.count(it->second)) {
        *out = sessions_[it->second];
        return Status::Ok();
      }
    }
    if (static_cast<int>(sessions_.size()) >= limits_.max_sessions)
      return {StatusCode::kResourceExhausted,
              "sessions: the server holds its maximum of " + std::to_string(limits_.max_sessions)};
  }
  // Build outside the table lock: building the model is the slow part of a
  // create, and every other call needs the table.
  auto e = std::make_shared<SessionEntry>();
  if (Status s = BuildModel(groom, MaterialDef{}, BodyDef{}, &e->model); !s.ok()) return s;
  e->state = MakeRestState(e->model);
  e->state.env = env;
  e->preset = preset;
  e->request_id = request_id;
  std::lock_guard<std::mutex> lock(mu_);
  if (!request_id.empty()) {  // a concurrent retry may have won
    auto it = by_request_.find(request_id);
    if (it != by_request_.end() && sessions_.count(it->second)) {
      *out = sessions_[it->second];
      return Status::Ok();
    }
  }
  if (Status s = NewId(client_id, &e->id); !s.ok()) return s;
  if (Status s = Add(e); !s.ok()) return s;
  if (!request_id.empty()) by_request_[request_id] = e->id;
  *out = e;
  return Status::Ok();
}

Status SessionManager::CheckSize(int wisps, int nodes, int strands) const {
  if (static_cast<int64_t>(wisps) * nodes > limits_.max_nodes)
    return {StatusCode::kResourceExhausted,
            "groom: wisp_count * nodes_per_skeleton exceeds " + std::to_string(limits_.max_nodes)};
  if (static_cast<int64_t>(wisps) * strands > limits_.max_strands)
    return {StatusCode::kResourceExhausted,
            "groom: wisp_count * strands_per_wisp exceeds " + std::to_string(limits_.max_strands)};
  return Status::Ok();
}

Status SessionManager::Import(HairModel model, HairState state, const std::string& client_id,
                              std::shared_ptr<SessionEntry>* out) {
  if (Status s = CheckSize(model.nwisp, model.nnode, model.nstrand); !s.ok()) return s;
  auto e = std::make_shared<SessionEntry>();
  e->model = std::move(model);
  e->state = std::move(state);
  e->preset = "snapshot";
  std::lock_guard<std::mutex> lock(mu_);
  if (Status s = NewId(client_id, &e->id); !s.ok()) return s;
  if (Status s = Add(e); !s.ok()) return s;
  *out = e;
  return Status::Ok();
}

Status SessionManager::Get(const std::string& name, std::shared_ptr<SessionEntry>* out) {
  static const std::string kPrefix = "sessions/";
  if (name.compare(0, kPrefix.size(), kPrefix) != 0 || name.size() == kPrefix.size())
    return InvalidArgument("name: must be sessions/{id}, got '" + name + "'");
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sessions_.find(name.substr(kPrefix.size()));
  if (it == sessions_.end()) return {StatusCode::kNotFound, "name: no session " + name};
  it->second->last_used = std::chrono::steady_clock::now();
  *out = it->second;
  return Status::Ok();
}

Status SessionManager::Delete(const std::string& name) {
  std::shared_ptr<SessionEntry> e;
  if (Status s = Get(name, &e); !s.ok()) return s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    sessions_.erase(e->id);
    if (!e->request_id.empty()) by_request_.erase(e->request_id);
  }
  TellRemoved({e->id});
  return Status::Ok();
}

std::vector<std::shared_ptr<SessionEntry>> SessionManager::List(const std::string& after, int limit,
                                                                bool* more) {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<SessionEntry>> out;
  auto it = after.empty() ? sessions_.begin() : sessions_.upper_bound(after);
  for (; it != sessions_.end() && static_cast<int>(out.size()) < limit; ++it)
    out.push_back(it->second);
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
        if (!it->second->request_id.empty()) by_request_.erase(it->second->request_id);
        reaped.push_back(it->first);
        it = sessions_.erase(it);
      } else {
        ++it;
      }
    }
  }
  TellRemoved(reaped);
  return static_cast<int>(reaped.size());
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

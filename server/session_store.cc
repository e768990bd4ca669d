#include "session_store.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "atomic_file.h"
#include "hairsim/sim/hash.h"
#include "hairsim/sim/snapshot.h"

namespace hairsim {
namespace {

constexpr char kMagic[4] = {'H', 'S', 'S', 'F'};
constexpr uint32_t kVersion = 1;

void PutString(std::string* out, const std::string& s) {
  const uint32_t n = static_cast<uint32_t>(s.size());
  out->append(reinterpret_cast<const char*>(&n), 4);
  *out += s;
}

bool GetString(const std::string& in, size_t* pos, std::string* s) {
  uint32_t n = 0;
  if (*pos + 4 > in.size()) return false;
  std::memcpy(&n, in.data() + *pos, 4);
  *pos += 4;
  if (n > 4096 || *pos + n > in.size()) return false;
  *s = in.substr(*pos, n);
  *pos += n;
  return true;
}

struct Stored {
  std::string id, tenant, preset, snapshot;
};

Status Parse(const std::string& bytes, Stored* out) {
  auto bad = [](const std::string& why) { return InvalidArgument(why); };
  if (bytes.size() < 4 + 4 + 8 || std::memcmp(bytes.data(), kMagic, 4) != 0)
    return bad("not a hairsim session file");
  uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + bytes.size() - 8, 8);
  if (sum != Fnv1a64(std::string_view(bytes).substr(0, bytes.size() - 8)))
    return bad("checksum mismatch");
  uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 4, 4);
  if (version != kVersion) return bad("unsupported version " + std::to_string(version));
  size_t pos = 8;
  if (!GetString(bytes, &pos, &out->id) || !GetString(bytes, &pos, &out->tenant) ||
      !GetString(bytes, &pos, &out->preset))
    return bad("truncated header");
  out->snapshot = bytes.substr(pos, bytes.size() - 8 - pos);
  return Status::Ok();
}

}  // namespace

Status SessionStore::Open(const std::string& dir, std::unique_ptr<SessionStore>* out) {
  for (const std::string& d : {dir, dir + "/rejected"})
    if (::mkdir(d.c_str(), 0700) != 0 && errno != EEXIST)
      return {StatusCode::kInternal,
              "--state-dir: cannot create " + d + ": " + std::strerror(errno)};
  const std::string probe = dir + "/.probe";
  if (Status s = WriteAtomically(dir, probe, "ok"); !s.ok()) return s;
  ::unlink(probe.c_str());
  out->reset(new SessionStore(dir));
  return Status::Ok();
}

SessionStore::~SessionStore() {
  if (sessions_ != nullptr) sessions_->RemoveListener(this);
}

void SessionStore::Attach(SessionManager* sessions) {
  sessions_ = sessions;
  sessions_->AddListener(this);
}

Status SessionStore::Save(const SessionEntry& e) {
  const std::string snapshot = SerializeSnapshot(e.model, e.state);
  std::string bytes(kMagic, 4);
  bytes.reserve(64 + e.id.size() + e.tenant.size() + e.preset.size() + snapshot.size());
  bytes.append(reinterpret_cast<const char*>(&kVersion), 4);
  PutString(&bytes, e.id);
  PutString(&bytes, e.tenant);
  PutString(&bytes, e.preset);
  bytes += snapshot;
  const uint64_t sum = Fnv1a64(bytes);
  bytes.append(reinterpret_cast<const char*>(&sum), 8);
  std::lock_guard<std::mutex> lock(LockOf(e.id));
  if (e.removed) return Status::Ok();
  return WriteAtomically(dir_, PathOf(e.id), bytes);
}

void SessionStore::SessionRemoved(const std::string& id) {
  std::lock_guard<std::mutex> lock(LockOf(id));
  ::unlink(PathOf(id).c_str());
}

int SessionStore::LoadAll(
    const std::function<Status(const std::string&, const std::string&, const std::string&,
                               HairModel, HairState)>& restore,
    const std::function<void(const std::string&)>& log) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir_.c_str())) {
    while (const dirent* ent = ::readdir(d)) {
      const std::string n = ent->d_name;
      if (n.size() > 8 && n.compare(n.size() - 8, 8, ".session") == 0) names.push_back(n);
    }
    ::closedir(d);
  }
  int restored = 0;
  for (const std::string& name : names) {
    const std::string path = dir_ + "/" + name;
    std::string bytes;
    Stored s;
    HairModel model;
    HairState state;
    Status st = ReadWholeFile(path, &bytes) ? Parse(bytes, &s) : InvalidArgument("unreadable");
    if (st.ok() && s.id + ".session" != name) st = InvalidArgument("its id is " + s.id);
    if (st.ok()) st = DeserializeSnapshot(s.snapshot, &model, &state);
    if (!st.ok()) {
      ::rename(path.c_str(), (dir_ + "/rejected/" + name).c_str());
      log("state-dir: " + name + " moved to rejected/: " + st.message());
      continue;
    }
    if (st = restore(s.id, s.tenant, s.preset, std::move(model), std::move(state)); !st.ok()) {
      log("state-dir: " + name + " not restored (kept): " + st.message());
      continue;
    }
    ++restored;
  }
  return restored;
}

}  // namespace hairsim

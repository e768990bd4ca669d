#include "hairsim/sim/state.h"

#include <cmath>
#include <cstring>
#include <string>

#include "hairsim/sim/body.h"
#include "hairsim/sim/environment.h"
#include "hairsim/sim/hash.h"
#include "hairsim/sim/model.h"
#include "skeleton.h"

namespace hairsim {

HairState MakeRestState(const HairModel& model) {
  HairState s;
  const int nn = model.NodeCount();
  s.x = model.rest_position;
  s.v.assign(nn, Vec3::Zero());
  s.wetness.assign(nn, 0.0);
  s.fixative.assign(nn, 0.0);
  s.fix_strength.assign(nn, 0.0);
  UpdateDerived(model, &s);
  return s;
}

void UpdateDerived(const HairModel& model, HairState* s) {
  const int nn = model.NodeCount();
  UpdateSubstanceDerived(model, s);  // the radii first: the press reads them
  s->local.resize(nn);
  s->frame.resize(nn);
  const PosedBody body(model.body, s->head_pose);
  const ScalpPress press{&body, s->wetness.data(), s->radius.data()};
  for (int w = 0; w < model.nwisp; ++w) {
    const int base = model.Node(w, 0);
    ComputeSkeletons(model, s->head_pose, press, w, s->x.data(), &s->frame[base], &s->local[base]);
  }
}

void UpdateSubstanceDerived(const HairModel& model, HairState* s) {
  const int nn = model.NodeCount();
  s->radius.resize(nn);
  s->mass.resize(nn);
  const MaterialDef& mat = model.material;
  for (int n = 0; n < nn; ++n) {
    const double f = s->wetness[n], g = s->fixative[n];
    // docs/MODEL.md 3: CR = DR - (DR - WR) f, m = m_dry (1 + 0.45 f) (+ fixative).
    s->radius[n] = model.dry_radius[n] - (model.dry_radius[n] - model.wet_radius) * f;
    s->mass[n] = model.dry_mass[n] * (1.0 + mat.wet_mass_gain * f + mat.fixative_mass_gain * g);
  }
}

namespace {

constexpr char kMagic[4] = {'H', 'S', 'S', 'T'};
constexpr uint32_t kVersion = 1;

class Writer {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&v);
    out.append(p, sizeof(T));
  }
  void PutVec(const Vec3& v) {
    Put(v.x());
    Put(v.y());
    Put(v.z());
  }
  std::string out;
};

class Reader {
 public:
  explicit Reader(const std::string& s) : s_(s) {}
  template <typename T>
  bool Get(T* v) {
    if (pos_ + sizeof(T) > s_.size()) return false;
    std::memcpy(v, s_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool GetVec(Vec3* v) { return Get(&v->x()) && Get(&v->y()) && Get(&v->z()); }
  bool Done() const { return pos_ == s_.size(); }
  size_t Remaining() const { return s_.size() - pos_; }

 private:
  const std::string& s_;
  size_t pos_ = 0;
};

void PutPose(Writer& w, const HeadPose& p) {
  w.PutVec(p.position);
  w.Put(p.rotation.w());
  w.Put(p.rotation.x());
  w.Put(p.rotation.y());
  w.Put(p.rotation.z());
}

// False when truncated, or not a pose: a position off the finite numbers or
// a rotation that is not (nearly) a unit quaternion.
bool GetPose(Reader& r, HeadPose* p) {
  double qw, qx, qy, qz;
  if (!r.GetVec(&p->position) || !r.Get(&qw) || !r.Get(&qx) || !r.Get(&qy) || !r.Get(&qz))
    return false;
  p->rotation = Quat(qw, qx, qy, qz);  // as written, so a round trip keeps every bit
  return p->position.allFinite() && std::abs(p->rotation.norm() - 1.0) < 1e-6;
}

}  // namespace

std::string SerializeState(const HairState& s) {
  Writer w;
  // The whole size up front (a header of under 512 bytes): appends never
  // reallocate.
  w.out.reserve(512 + s.x.size() * kStateBytesPerNode + s.bonds.size() * kStateBytesPerBond);
  w.out.append(kMagic, 4);
  w.Put(kVersion);
  w.Put(s.time);
  w.Put(s.steps);
  PutPose(w, s.head_pose);
  PutPose(w, s.head_target);
  // Environment, field by field (no padding bytes in the stream).
  const Environment& e = s.env;
  w.PutVec(e.gravity);
  w.PutVec(e.wind.direction);
  for (double d : {e.wind.speed, e.wind.gust_amplitude, e.wind.gust_frequency, e.wind.turbulence,
                   e.wind.turbulence_scale})
    w.Put(d);
  w.Put(e.wind.seed);
  w.Put(e.humidity);
  w.Put(e.temperature);
  w.Put(static_cast<uint8_t>(e.dryer.on));
  w.PutVec(e.dryer.origin);
  w.PutVec(e.dryer.direction);
  for (double d : {e.dryer.half_angle, e.dryer.range, e.dryer.speed, e.dryer.temperature}) w.Put(d);
  // Per-node arrays.
  const uint32_t nn = static_cast<uint32_t>(s.x.size());
  w.Put(nn);
  for (uint32_t n = 0; n < nn; ++n) {
    w.PutVec(s.x[n]);
    w.PutVec(s.v[n]);
    w.Put(s.wetness[n]);
    w.Put(s.fixative[n]);
    w.Put(s.fix_strength[n]);
  }
  w.Put(static_cast<uint32_t>(s.bonds.size()));
  for (const Bond& b : s.bonds) {
    w.Put(static_cast<int32_t>(b.a));
    w.Put(static_cast<int32_t>(b.b));
    w.Put(b.rest_length);
    w.Put(b.stiffness);
  }
  return std::move(w.out);
}

Status DeserializeState(const HairModel& model, const std::string& bytes, HairState* out) {
  auto bad = [](const std::string& why) { return InvalidArgument("state: " + why); };
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 4) != 0)
    return bad("not a hairsim state (bad magic)");
  Reader r(bytes);
  char magic[4];
  for (char& c : magic) r.Get(&c);
  uint32_t version;
  r.Get(&version);
  if (version != kVersion) return bad("unsupported version " + std::to_string(version));
  HairState s;
  Environment& e = s.env;
  uint8_t dryer_on = 0;
  uint32_t nn = 0;
  bool ok = r.Get(&s.time) && r.Get(&s.steps) && GetPose(r, &s.head_pose) &&
            GetPose(r, &s.head_target) && r.GetVec(&e.gravity) && r.GetVec(&e.wind.direction) &&
            r.Get(&e.wind.speed) && r.Get(&e.wind.gust_amplitude) &&
            r.Get(&e.wind.gust_frequency) && r.Get(&e.wind.turbulence) &&
            r.Get(&e.wind.turbulence_scale) && r.Get(&e.wind.seed) && r.Get(&e.humidity) &&
            r.Get(&e.temperature) && r.Get(&dryer_on) && r.GetVec(&e.dryer.origin) &&
            r.GetVec(&e.dryer.direction) && r.Get(&e.dryer.half_angle) && r.Get(&e.dryer.range) &&
            r.Get(&e.dryer.speed) && r.Get(&e.dryer.temperature) && r.Get(&nn);
  if (!ok) return bad("truncated header, or a head pose that is not one");
  // 0 or 1 only: any other byte would read as on and be written back as 1,
  // so the snapshot would not round-trip bit for bit.
  if (dryer_on > 1) return bad("environment.dryer.on: must be 0 or 1");
  e.dryer.on = dryer_on != 0;
  if (!std::isfinite(s.time) || s.time < 0) return bad("time: must be finite and >= 0");
  if (Status st = ValidateEnvironment(e); !st.ok()) return bad(st.message());
  if (static_cast<int>(nn) != model.NodeCount())
    return bad("has " + std::to_string(nn) + " nodes, the model has " +
               std::to_string(model.NodeCount()));
  if (r.Remaining() < nn * kStateBytesPerNode + 4) return bad("truncated node arrays");
  s.x.resize(nn);
  s.v.resize(nn);
  s.wetness.resize(nn);
  s.fixative.resize(nn);
  s.fix_strength.resize(nn);
  for (uint32_t n = 0; n < nn && ok; ++n)
    ok = r.GetVec(&s.x[n]) && r.GetVec(&s.v[n]) && r.Get(&s.wetness[n]) && r.Get(&s.fixative[n]) &&
         r.Get(&s.fix_strength[n]);
  uint32_t nb = 0;
  ok = ok && r.Get(&nb);
  if (!ok) return bad("truncated node arrays");
  auto unit = [](double f) { return f >= 0.0 && f <= 1.0; };  // false for NaN
  for (uint32_t n = 0; n < nn; ++n)
    if (!s.x[n].allFinite() || !s.v[n].allFinite() || !unit(s.wetness[n]) || !unit(s.fixative[n]) ||
        !unit(s.fix_strength[n]))
      return bad("node " + std::to_string(n) +
                 ": position and velocity must be finite, wetness, fixative and strength in "
                 "[0, 1]");
  if (nb > 64u * nn || nb > kMaxBonds)
    return bad("bond count " + std::to_string(nb) + " is implausible");
  if (r.Remaining() != nb * kStateBytesPerBond)
    return bad(r.Remaining() < nb * kStateBytesPerBond ? "truncated bonds" : "trailing bytes");
  s.bonds.resize(nb);
  for (Bond& b : s.bonds) {
    int32_t a = 0, c = 0;
    ok = ok && r.Get(&a) && r.Get(&c) && r.Get(&b.rest_length) && r.Get(&b.stiffness);
    b.a = a;
    b.b = c;
    if (ok && (a < 0 || c < 0 || a >= static_cast<int>(nn) || c >= static_cast<int>(nn)))
      return bad("bond node index out of range");
    if (ok && !(std::isfinite(b.rest_length) && b.rest_length >= 0 && std::isfinite(b.stiffness) &&
                b.stiffness >= 0))
      return bad("bond rest length and stiffness must be finite and >= 0");
  }
  if (!ok) return bad("truncated bonds");
  if (!r.Done()) return bad("trailing bytes");
  UpdateDerived(model, &s);
  *out = std::move(s);
  return Status::Ok();
}

uint64_t StateHash(const HairState& state) {
  return Fnv1a64(SerializeState(state));
}

}  // namespace hairsim

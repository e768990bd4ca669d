#include "hairsim/sim/snapshot.h"

#include <cstring>

#include "hairsim/sim/groom_import.h"
#include "hairsim/sim/head_mesh.h"

namespace hairsim {
namespace {

constexpr char kMagic[4] = {'H', 'S', 'S', 'N'};
// Version 2 added the hair-hair interaction and its volume_* fields; a
// version 1 snapshot (the pairwise model, the only one then) still loads.
// Version 3 added the imported groom (a flag, then its arrays). Version 5
// added groom.children_per_wisp and material.wet_adhesion(_reach)
// (earlier sessions were made without children or adhesion and load
// without them).
constexpr uint32_t kVersion = 5;

// Bytes of an imported groom's arrays for a groom of these counts.
uint64_t ImportedBytes(const GroomDef& g) {
  const uint64_t wisps = static_cast<uint64_t>(g.wisp_count);
  const uint64_t slots = wisps * static_cast<uint64_t>(g.strands_per_wisp);
  return wisps * g.nodes_per_skeleton * (24 + 8) + slots * g.nodes_per_skeleton * 3 * 4 +
         slots * 24 + 4 + 4 + 8;
}

// The imported groom's arrays, in both directions (sizes from the groom's
// counts, set before a read).
template <typename F>
void VisitImported(ImportedGroom& m, F&& f) {
  for (Vec3& v : m.skeleton) f(v.x()), f(v.y()), f(v.z());
  for (double& r : m.radius) f(r);
  for (float& p : m.points) f(p);
  for (Vec3& c : m.strand_color) f(c.x()), f(c.y()), f(c.z());
  f(m.strands), f(m.dropped), f(m.scale);
}

void SizeImported(const GroomDef& g, ImportedGroom* m) {
  m->nwisp = g.wisp_count;
  m->nstrand = g.strands_per_wisp;
  m->nnode = g.nodes_per_skeleton;
  const size_t wisps = g.wisp_count, slots = wisps * g.strands_per_wisp;
  m->skeleton.resize(wisps * g.nodes_per_skeleton);
  m->radius.resize(wisps * g.nodes_per_skeleton);
  m->points.resize(slots * g.nodes_per_skeleton * 3);
  m->strand_color.resize(slots);
}

// Every field of the definitions of a snapshot of `version`, listed once
// for both directions.
template <typename F>
void VisitDefs(uint32_t version, GroomDef& g, MaterialDef& m, BodyDef& b, F&& f) {
  if (version < 5) g.children_per_wisp = 0, m.wet_adhesion = 0.0;  // as they were made
  int style = static_cast<int>(g.style);
  f(style);
  g.style = static_cast<HairStyle>(style);
  f(g.length), f(g.wisp_count), f(g.strands_per_wisp), f(g.nodes_per_skeleton);
  f(g.curl_radius), f(g.curl_period), f(g.wisp_radius), f(g.length_jitter);
  f(g.color.x()), f(g.color.y()), f(g.color.z()), f(g.color_jitter), f(g.seed);
  f(m.strand_radius), f(m.strand_density), f(m.root_mass_factor), f(m.bend_stiffness);
  f(m.root_bend_factor), f(m.stretch_stiffness), f(m.segment_damping), f(m.air_drag);
  f(m.wet_mass_gain), f(m.wet_klen_factor), f(m.wet_bend_factor), f(m.fixative_klen_factor);
  f(m.fixative_bend_factor), f(m.fixative_mass_gain), f(m.bond_stiffness);
  f(m.bond_break_stretch), f(m.bond_reach), f(m.bond_min_fixative), f(m.bond_wash_rate);
  f(m.fixative_wash_rate), f(m.body_friction), f(m.body_contact_stiffness);
  f(m.body_contact_margin), f(m.body_contact_damping), f(m.hair_parallel_damping);
  f(m.hair_separation), f(m.body_iterations), f(m.evaporation_rate), f(m.dryer_drying_rate);
  for (Vec3* v :
       {&b.head_center, &b.head_radii, &b.neck.a, &b.neck.b, &b.shoulders.a, &b.shoulders.b})
    f(v->x()), f(v->y()), f(v->z());
  f(b.neck.radius), f(b.shoulders.radius);
  if (version < 2) return;
  int interaction = static_cast<int>(m.hair_interaction);
  f(interaction);
  m.hair_interaction = static_cast<HairInteraction>(interaction);
  f(m.volume_friction), f(m.volume_friction_wet), f(m.volume_friction_fixative);
  f(m.volume_wet_density_gain), f(m.volume_push);
  if (version >= 5)
    f(g.children_per_wisp), f(m.wet_adhesion), f(m.wet_adhesion_damping), f(m.wet_adhesion_reach);
}

}  // namespace

std::string SerializeSnapshot(const HairModel& model, const HairState& state) {
  std::string out(kMagic, 4);
  auto put = [&](const auto& v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(kVersion);
  GroomDef g = model.groom;
  MaterialDef m = model.material;
  BodyDef b = model.body;
  VisitDefs(kVersion, g, m, b, [&](auto& v) { put(v); });
  put(static_cast<uint8_t>(g.imported != nullptr));
  if (g.imported != nullptr) {
    ImportedGroom copy = *g.imported;
    VisitImported(copy, [&](auto& v) { put(v); });
  }
  // Version 4: a mesh head's vertices and triangles (its field is built again).
  const HeadMesh* mesh = b.head_mesh.get();
  put(static_cast<uint8_t>(mesh != nullptr));
  if (mesh != nullptr) {
    put(static_cast<uint32_t>(mesh->vertices.size()));
    put(static_cast<uint32_t>(mesh->triangles.size()));
    for (const Vec3& v : mesh->vertices) put(v.x()), put(v.y()), put(v.z());
    for (const auto& t : mesh->triangles) put(t[0]), put(t[1]), put(t[2]);
  }
  const std::string s = SerializeState(state);
  out.reserve(out.size() + 8 + s.size());
  put(static_cast<uint64_t>(s.size()));
  out += s;
  return out;
}

namespace {

// The header of a snapshot: its definitions, and where the state starts.
struct Header {
  GroomDef groom;
  MaterialDef material;
  BodyDef body;
  std::shared_ptr<HeadMesh> mesh;  // a mesh head as read, its field not yet built
  size_t state_pos = 0;
};

Status BadSnapshot(const std::string& why) {
  return InvalidArgument("snapshot: " + why);
}

Status ReadHeader(const std::string& bytes, Header* h) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 4) != 0)
    return BadSnapshot("not a hairsim snapshot (bad magic)");
  size_t pos = 4;
  bool ok = true;
  auto get = [&](auto& v) {
    if (pos + sizeof v > bytes.size()) {
      ok = false;
      return;
    }
    std::memcpy(&v, bytes.data() + pos, sizeof v);
    pos += sizeof v;
  };
  uint32_t version = 0;
  get(version);
  if (version < 1 || version > kVersion)
    return BadSnapshot("unsupported version " + std::to_string(version));
  VisitDefs(version, h->groom, h->material, h->body, [&](auto& v) { get(v); });
  uint8_t imported = 0;
  if (version >= 3) get(imported);
  if (ok && imported > 1) return BadSnapshot("bad imported-groom flag");
  if (ok && imported == 1) {
    const GroomDef& g = h->groom;
    if (Status s = ValidateGroomDef(g); !s.ok()) return BadSnapshot(s.message());
    // Its arrays are sized by the groom's counts: the bytes must hold them first.
    if (ImportedBytes(g) > bytes.size() - pos)
      return BadSnapshot("truncated: the imported groom needs " + std::to_string(ImportedBytes(g)) +
                         " bytes");
    auto m = std::make_shared<ImportedGroom>();
    SizeImported(g, m.get());
    VisitImported(*m, [&](auto& v) { get(v); });
    h->groom.imported = std::move(m);
  }
  uint8_t has_mesh = 0;
  if (version >= 4) get(has_mesh);
  if (ok && has_mesh > 1) return BadSnapshot("bad head-mesh flag");
  if (ok && has_mesh == 1) {
    uint32_t nv = 0, nt = 0;
    get(nv), get(nt);
    if (ok && (nv > kMaxHeadMeshVertices || nt > kMaxHeadMeshTriangles))
      return BadSnapshot("a head mesh of " + std::to_string(nv) + " vertices and " +
                         std::to_string(nt) + " triangles, over the limits");
    if (ok && uint64_t{nv} * 24 + uint64_t{nt} * 12 > bytes.size() - pos)
      return BadSnapshot("truncated: the head mesh");
    auto m = std::make_shared<HeadMesh>();
    m->vertices.resize(ok ? nv : 0);
    m->triangles.resize(ok ? nt : 0);
    for (Vec3& v : m->vertices) get(v.x()), get(v.y()), get(v.z());
    for (auto& t : m->triangles) get(t[0]), get(t[1]), get(t[2]);
    h->mesh = std::move(m);
  }
  uint64_t size = 0;
  get(size);
  if (!ok || size != bytes.size() - pos) return BadSnapshot("truncated");
  const GroomDef& g = h->groom;
  if (g.style != HairStyle::kStraight && g.style != HairStyle::kWavy &&
      g.style != HairStyle::kCurly)
    return BadSnapshot("unknown hair style");
  if (Status s = ValidateGroomDef(g); !s.ok()) return BadSnapshot(s.message());
  // The state holds every node's record: a groom the bytes cannot hold is
  // refused before its model is built.
  const uint64_t nodes = static_cast<uint64_t>(g.wisp_count) * g.nodes_per_skeleton;
  if (size < nodes * kStateBytesPerNode)
    return BadSnapshot("truncated: " + std::to_string(size) + " bytes of state cannot hold " +
                       std::to_string(nodes) + " nodes");
  h->state_pos = pos;
  return Status::Ok();
}

}  // namespace

size_t MaxSnapshotBytes(int64_t max_nodes, int64_t max_imported_points) {
  const size_t empty = SerializeSnapshot(HairModel{}, HairState{}).size();
  // An imported groom: per node 32 bytes, per strand point 12 and per
  // strand (a third of a point at most) 24, and its three counts.
  const size_t imported = max_imported_points > 0
                              ? static_cast<size_t>(max_nodes) * 32 +
                                    static_cast<size_t>(max_imported_points) * (12 + 8) + 16
                              : 0;
  const size_t mesh = 8 + kMaxHeadMeshVertices * 24 + kMaxHeadMeshTriangles * 12;
  return empty + static_cast<size_t>(max_nodes) * kStateBytesPerNode +
         kMaxBonds * kStateBytesPerBond + imported + mesh;
}

Status ReadSnapshotGroom(const std::string& bytes, GroomDef* groom) {
  Header h;
  if (Status s = ReadHeader(bytes, &h); !s.ok()) return s;
  *groom = h.groom;
  return Status::Ok();
}

Status DeserializeSnapshot(const std::string& bytes, HairModel* model, HairState* state) {
  Header h;
  if (Status s = ReadHeader(bytes, &h); !s.ok()) return s;
  if (h.mesh != nullptr) {
    if (Status s = BuildHeadField(h.mesh.get()); !s.ok()) return BadSnapshot(s.message());
    h.body.head_mesh = h.mesh;
    h.groom.head_mesh = h.mesh;
  }
  HairModel built;
  if (Status s = BuildModel(h.groom, h.material, h.body, &built); !s.ok())
    return BadSnapshot(s.message());
  HairState st;
  if (Status s = DeserializeState(built, bytes.substr(h.state_pos), &st); !s.ok())
    return BadSnapshot(s.message());
  *model = std::move(built);
  *state = std::move(st);
  return Status::Ok();
}

}  // namespace hairsim

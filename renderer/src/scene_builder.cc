#include "hairsim/renderer/scene_builder.h"

#include "hairsim/sim/body.h"
#include "hairsim/sim/geometry.h"
#include "hairsim/sim/head_mesh.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"

namespace hairsim {
namespace {

void AddVertex(BodyMesh* m, const Vec3& p, const Vec3& n) {
  for (int k = 0; k < 3; ++k) {
    m->position.push_back(static_cast<float>(p[k]));
    m->normal.push_back(static_cast<float>(n[k]));
  }
}

// Latitude-longitude grid of (rings + 1) x (segments + 1) vertices from
// fn(u in [0,1], v in [0,1]) -> (position, normal).
template <typename Fn>
void AddGrid(BodyMesh* m, int rings, int segments, Fn fn) {
  const uint32_t base = static_cast<uint32_t>(m->position.size() / 3);
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      Vec3 p, n;
      fn(static_cast<double>(r) / rings, static_cast<double>(s) / segments, &p, &n);
      AddVertex(m, p, n);
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = base + r * (segments + 1) + s, b = a + segments + 1;
      m->index.insert(m->index.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
}

void AddCapsule(BodyMesh* m, const Capsule& c) {
  const Vec3 axis = c.b - c.a;
  const double len = axis.norm();
  const Frame f = MakeFrame(len > 1e-9 ? Vec3(axis / len) : Vec3::UnitY(), Vec3::UnitZ());
  // One grid: a sphere split at its equator and stretched by the axis length.
  AddGrid(m, 24, 32, [&](double u, double v, Vec3* p, Vec3* n) {
    const double polar = u * kPi, az = v * 2.0 * kPi;
    *n = std::cos(polar) * -f.t + std::sin(polar) * (std::cos(az) * f.u + std::sin(az) * f.v);
    const Vec3 centre = u < 0.5 ? c.a : c.b;
    *p = centre + c.radius * *n;
  });
}

// A mesh head's triangles, posed, wound as the grids are (clockwise from
// outside: the mesh's own counter-clockwise order reversed).
void AddHeadMesh(BodyMesh* m, const HeadMesh& head, const HeadPose& pose) {
  const auto base = static_cast<uint32_t>(m->position.size() / 3);
  for (size_t v = 0; v < head.vertices.size(); ++v) {
    const Vec3 p = pose.Apply(head.vertices[v]), n = pose.rotation * head.normals[v];
    for (int k = 0; k < 3; ++k) {
      m->position.push_back(static_cast<float>(p[k]));
      m->normal.push_back(static_cast<float>(n[k]));
    }
  }
  for (const auto& t : head.triangles)
    m->index.insert(m->index.end(), {base + t[0], base + t[2], base + t[1]});
}

}  // namespace

BodyMesh MakeBodyMesh(const BodyDef& body, const HeadPose& pose) {
  BodyMesh m;
  if (body.head_mesh != nullptr) {
    AddHeadMesh(&m, *body.head_mesh, pose);
    AddCapsule(&m, body.neck);
    AddCapsule(&m, body.shoulders);
    return m;
  }
  const Vec3 r = body.head_radii;
  AddGrid(&m, 32, 48, [&](double u, double v, Vec3* p, Vec3* n) {
    const double polar = u * kPi, az = v * 2.0 * kPi;
    const Vec3 unit(std::sin(polar) * std::cos(az), std::cos(polar),
                    std::sin(polar) * std::sin(az));
    *p = pose.Apply(body.head_center + unit.cwiseProduct(r));
    *n = (pose.rotation * unit.cwiseQuotient(r)).normalized();
  });
  AddCapsule(&m, body.neck);
  AddCapsule(&m, body.shoulders);
  return m;
}

RenderScene MakeSessionScene(const HairModel& model, const HairState& state,
                             const StrandGeometry* strands) {
  RenderScene scene;
  scene.strands = strands;
  scene.body = MakeBodyMesh(model.body, state.head_pose);
  return scene;
}

void BuildViewStrands(const RenderScene& scene, const HairModel& model, const HairState& state,
                      int subdivisions, ThreadPool* pool, std::vector<int>* wisp_stride,
                      StrandGeometry* out) {
  const float radius = static_cast<float>(model.material.strand_radius);
  WispStrides(scene, radius, state.local, model.nnode, model.nstrand, wisp_stride);
  BuildStrandGeometry(model, state, subdivisions, pool, out,
                      MayDrawChildren(scene, radius, state.local), wisp_stride);
}

Camera Figure5Camera() {
  return NamedCamera(NamedView::kThreeQuarter, Vec3(0.05, -0.15, 0.0), 1.35);
}

}  // namespace hairsim

// Groom generation: roots on the scalp, a combed rest path for each global
// skeleton, curls or waves as local offsets, masses and stiffnesses.
#include "hairsim/sim/model.h"

#include <algorithm>

#include "child_strands.h"
#include "forces.h"
#include "hair_volume.h"
#include "hairsim/sim/groom_import.h"
#include "rng.h"
#include "skeleton.h"

namespace hairsim {
namespace {

// Normalised head-frame position of a root (ellipsoid mapped to unit sphere).
Vec3 HeadUnit(const BodyDef& body, const Vec3& p) {
  return (p - body.head_center).cwiseQuotient(body.head_radii);
}

// Scalp region (decision): above the ears all round, above the forehead in
// front, and not over the ears.
bool OnScalp(const Vec3& q) {
  if (q.y() < -0.3) return false;                                             // below the hairline
  if (q.z() > 0.2 && q.y() < 0.5) return false;                               // face and forehead
  if (std::abs(q.x()) > 0.75 && q.y() < 0.15 && q.z() > -0.35) return false;  // ears
  return true;
}

ScalpSection Classify(const Vec3& q) {
  if (q.z() > 0.45) return ScalpSection::kFringe;
  if (q.y() > 0.75) return ScalpSection::kCrown;
  if (q.y() < 0.05 && q.z() < 0.0) return ScalpSection::kNape;
  if (q.x() > 0.4) return ScalpSection::kLeft;  // the person's left is +x (facing +z)
  if (q.x() < -0.4) return ScalpSection::kRight;
  return ScalpSection::kBack;
}

// Fibonacci-sphere points on the unit sphere, filtered to the scalp: a total
// is searched so that exactly `count` fall on the scalp, evenly spread.
std::vector<Vec3> ScalpPoints(int count) {
  auto points = [](int total) {
    std::vector<Vec3> out;
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < total; ++k) {
      const double y = 1.0 - 2.0 * (k + 0.5) / total;
      const double r = std::sqrt(std::max(0.0, 1.0 - y * y));
      const Vec3 q(r * std::cos(golden * k), y, r * std::sin(golden * k));
      if (OnScalp(q)) out.push_back(q);
    }
    return out;
  };
  int total = count;
  while (static_cast<int>(points(total).size()) < count) total = total * 5 / 4 + 1;
  // Shrink back to the smallest total with enough points.
  int lo = total * 4 / 5, hi = total;
  while (lo + 1 < hi) {
    const int mid = (lo + hi) / 2;
    (static_cast<int>(points(mid).size()) >= count ? hi : lo) = mid;
  }
  std::vector<Vec3> out = points(hi);
  out.resize(count);
  return out;
}

// Pushes p out of the body so that a sphere of radius `clearance` fits.
Vec3 ClearOfBody(const PosedBody& body, const Vec3& p, double clearance) {
  Vec3 q = p;
  for (int it = 0; it < 4; ++it) {
    double s;
    const BodyContact c = CapsuleBodyContact(body, q, q, clearance, &s);
    if (c.depth <= 0.0) break;
    q += c.normal * c.depth;
  }
  return q;
}

// Rest path of a global skeleton (decision: a simple comb). On the head the
// hair follows the scalp downward, swept back and away from the face; below
// the ears it falls with a slight outward flare. Returns nnode points.
// `rest` is the body at rest (HeadPose{}).
std::vector<Vec3> CombPath(const PosedBody& rest, const Vec3& root, const Vec3& normal, double seg,
                           int nnode, double clearance, Rng& rng) {
  const BodyDef& body = *rest.body;
  std::vector<Vec3> p(nnode);
  p[0] = root;
  const Vec3 q = HeadUnit(body, root);
  // Back at least 0.6: at the crown the scalp's tangent plane is level and
  // gravity has no part in it, so the sweep alone must lead the hair down
  // the head (with q.z for its backward part, crown wisps grew straight up).
  Vec3 sweep(q.x(), 0.0, std::min(q.z(), -0.6));
  if (q.z() > 0.2) sweep.x() += (q.x() >= 0.0 ? 1.0 : -1.0) * 1.2;  // part the fringe sideways
  // Roots leave the scalp at 45 degrees, leaning along the comb's flow on
  // the scalp (gravity plus sweep, in the tangent plane).
  const Vec3 flow = Vec3(0.0, -1.0, 0.0) + 0.4 * sweep;
  const Vec3 along = (flow - normal * normal.dot(flow)).normalized();
  Vec3 dir = (along + normal).normalized();
  const double ear_y = body.head_center.y() - kEarLine * body.head_radii.y();
  const double jitter = 0.15;
  // Layering (decision): hair lies on the hair rooted below it, so a wisp
  // stands off the scalp by a fraction of the length it has travelled over
  // it; wisps rooted near the hairline stay close to the skin.
  const double layer_gain = 0.12;
  double travelled = 0.0;
  for (int i = 1; i < nnode; ++i) {
    const Vec3& prev = p[i - 1];
    Vec3 outward = prev - body.head_center;
    outward.y() = 0.0;
    outward = outward.squaredNorm() > 1e-12 ? Vec3(outward.normalized()) : Vec3(0.0, 0.0, -1.0);
    Vec3 desired;
    if (prev.y() > ear_y) {
      // Follow the scalp: gravity projected onto the head's tangent plane,
      // and back down toward the scalp where the path stands more than
      // kSlack above the height the layering gives it (the roots leave at
      // 45 degrees, and over the crown the tangent plane alone would carry
      // the hair on level, out past the back of the head).
      Vec3 n;
      const double height = HeadSignedDistance(rest, prev, &n);
      const Vec3 g = Vec3(0.0, -1.0, 0.0) + 0.4 * sweep;
      desired = g - n * std::min(0.0, n.dot(g));
      constexpr double kSlack = 0.02;  // m: the figure-5 crown wisp rose 18 cm, now 9
      const double above = height - (clearance + layer_gain * travelled + kSlack);
      desired -= n * std::clamp(above / seg, 0.0, 1.0);
    } else {
      desired = Vec3(0.0, -1.0, 0.0) + 0.2 * outward;
    }
    desired += jitter * Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    dir = (dir + 0.7 * desired.normalized()).normalized();
    if (prev.y() > ear_y) travelled += seg;
    const double lift = clearance + layer_gain * travelled;
    p[i] = ClearOfBody(rest, prev + seg * dir, lift);
    // Keep the segment length after clearing: re-project onto the sphere of radius seg.
    p[i] = prev + (p[i] - prev).normalized() * seg;
    p[i] = ClearOfBody(rest, p[i], lift);
    dir = (p[i] - prev).normalized();
  }
  return p;
}

// A path smoothed by weights (1, 2, 3, 2, 1) over its neighbours (the
// ends clamped), its first point kept: an imported wisp's global skeleton,
// its curls averaged out.
std::vector<Vec3> SmoothPath(const std::vector<Vec3>& p) {
  const int n = static_cast<int>(p.size());
  std::vector<Vec3> out(n);
  out[0] = p[0];
  for (int i = 1; i < n; ++i) {
    Vec3 sum = Vec3::Zero();
    for (int j = -2; j <= 2; ++j) sum += (3.0 - std::abs(j)) * p[std::clamp(i + j, 0, n - 1)];
    out[i] = sum / 9.0;
  }
  return out;
}

// Lifts wisp w's rest skeleton off the body where a local capsule of its
// rest would start inside it (an imported groom lies where its file put it,
// a generated one is combed clear): the node at the capsule's far end and
// every node beyond (from the near end if the contact is nearer it) move
// out along the contact normal by its depth, until none is left or 2 nnode
// moves. True if it moved anything (the rest lengths and frames are then
// stale).
bool LiftOffBody(const PosedBody& rest, int w, HairModel* m) {
  const int nn = m->nnode, base = m->Node(w, 0);
  std::vector<Frame> frames(nn);
  std::vector<Vec3> local(nn);
  bool moved = false;
  for (int moves = 0; moves < 2 * nn; ++moves) {
    ComputeSkeletons(*m, HeadPose{}, ScalpPress{}, w, m->rest_position.data(), frames.data(),
                     local.data());
    int i = 1;
    BodyContact c;
    double s = 0.0;
    for (; i < nn; ++i) {
      c = CapsuleBodyContact(rest, local[i - 1], local[i], m->dry_radius[base + i], &s);
      if (c.depth > 0.0) break;
    }
    if (i == nn) break;
    // From the capsule's near node when it is deepest there (not the root).
    const int from = s < 0.5 && i > 1 ? i - 1 : i;
    for (int j = from; j < nn; ++j) m->rest_position[base + j] += (c.depth + 1e-4) * c.normal;
    moved = true;
  }
  return moved;
}

// The strands wisp w has at each of its nodes: all of them for a
// generated wisp; an imported one's that reach the node (at least one).
std::vector<int> StrandsAtNodes(const HairModel& m, const ImportedGroom* g, int w) {
  std::vector<int> cover(m.nnode, m.nstrand);
  if (g == nullptr) return cover;
  for (int i = 0; i < m.nnode; ++i) {
    cover[i] = 0;
    for (int k = 0; k < m.nstrand; ++k)
      cover[i] +=
          !std::isnan(g->points[((static_cast<size_t>(w) * m.nstrand + k) * m.nnode + i) * 3]);
    cover[i] = std::max(cover[i], 1);
  }
  return cover;
}

// Each imported strand's points as offsets (t, u, v) from the rest local
// skeleton, in its cross-section frames and node radii: what
// BuildStrandGeometry draws at rest is the file's strand.
std::vector<float> ImportedStrandOffsets(const HairModel& m, const ImportedGroom& g) {
  const int nn = m.nnode;
  std::vector<float> out(g.points.size());
  std::vector<Frame> frames(nn), cross(nn);
  std::vector<Vec3> local(nn);
  for (int w = 0; w < m.nwisp; ++w) {
    const int base = m.Node(w, 0);
    // ComputeSkeletons indexes x by node over all wisps; frames and local
    // are this wisp's.
    ComputeSkeletons(m, HeadPose{}, ScalpPress{}, w, m.rest_position.data(), frames.data(),
                     local.data());
    CrossSectionFrames(frames[0], local.data(), nn, cross.data());
    for (int k = 0; k < m.nstrand; ++k) {
      const size_t at = (static_cast<size_t>(w) * m.nstrand + k) * nn * 3;
      for (int i = 0; i < nn; ++i) {
        const float* p = &g.points[at + 3 * i];
        const Vec3 d = (Vec3(p[0], p[1], p[2]) - local[i]) / m.dry_radius[base + i];
        out[at + 3 * i] = static_cast<float>(d.dot(cross[i].t));  // NaN stays NaN
        out[at + 3 * i + 1] = static_cast<float>(d.dot(cross[i].u));
        out[at + 3 * i + 2] = static_cast<float>(d.dot(cross[i].v));
      }
    }
  }
  return out;
}

}  // namespace

Status BuildModel(const GroomDef& groom, const MaterialDef& material, const BodyDef& body,
                  HairModel* out) {
  if (Status s = ValidateGroomDef(groom); !s.ok()) return s;
  if (Status s = ValidateMaterialDef(material); !s.ok()) return s;
  if (Status s = ValidateBodyDef(body); !s.ok()) return s;
  const PosedBody rest(body, HeadPose{});  // every contact query below is at rest
  if (const ImportedGroom* g = groom.imported.get(); g != nullptr) {
    const size_t nodes = static_cast<size_t>(g->nwisp) * g->nnode;
    if (g->nwisp != groom.wisp_count || g->nstrand != groom.strands_per_wisp ||
        g->nnode != groom.nodes_per_skeleton || g->skeleton.size() != nodes ||
        g->radius.size() != nodes || g->points.size() != nodes * g->nstrand * 3 ||
        g->strand_color.size() != static_cast<size_t>(g->nwisp) * g->nstrand)
      return InvalidArgument("groom.imported: its counts and arrays disagree with the groom's");
    for (const Vec3& p : g->skeleton)
      if (!(p.cwiseAbs().maxCoeff() <= 5.0))
        return InvalidArgument("groom.imported: a skeleton point is not within 5 m");
    for (size_t n = 0; n < g->radius.size(); ++n)
      if (!(g->radius[n] > 0.0 && g->radius[n] <= 1.0))
        return InvalidArgument("groom.imported: node " + std::to_string(n) +
                               " has no radius in (0, 1] m");
    for (int w = 0; w < g->nwisp; ++w)
      if (!((g->skeleton[static_cast<size_t>(w) * g->nnode + 1] -
             g->skeleton[static_cast<size_t>(w) * g->nnode])
                .squaredNorm() > 0.0))
        return InvalidArgument("groom.imported: wisp " + std::to_string(w) +
                               " has no first segment to frame its root");
  }
  HairModel m;
  m.groom = groom;
  m.material = material;
  m.body = body;
  m.nwisp = groom.wisp_count;
  m.nnode = groom.nodes_per_skeleton;
  m.nstrand = groom.strands_per_wisp;
  m.nchild = groom.children_per_wisp;
  const int nn = m.NodeCount();
  m.root_position.resize(m.nwisp);
  m.root_frame.resize(m.nwisp);
  m.section.resize(m.nwisp);
  m.color.resize(m.nwisp);
  m.rest_position.resize(nn);
  m.rest_global_length.assign(nn, 0.0);
  m.local_length.assign(nn, 0.0);
  m.style_dir.assign(nn, Eigen::Vector2d(1.0, 0.0));
  m.rest_bend_frame.assign(nn, Mat3::Identity());
  m.dry_mass.assign(nn, 0.0);
  m.bend_stiffness.assign(nn, 0.0);
  m.stretch_stiffness.assign(nn, 0.0);
  m.drag.assign(nn, 0.0);
  m.dry_radius.assign(nn, groom.wisp_radius);
  m.wet_radius = std::sqrt(static_cast<double>(m.nstrand)) * material.strand_radius;
  m.strand_offset.resize(static_cast<size_t>(m.nwisp) * m.nstrand);
  m.strand_color.resize(static_cast<size_t>(m.nwisp) * m.nstrand);

  const std::vector<Vec3> scalp = ScalpPoints(m.nwisp);
  const double clearance = groom.wisp_radius + 0.001;
  const double strand_linear_density =
      material.strand_density * kPi * material.strand_radius * material.strand_radius;  // kg/m
  std::vector<Frame> frames(m.nnode);

  const ImportedGroom* imported = groom.imported.get();
  for (int w = 0; w < m.nwisp; ++w) {
    Rng rng(MixSeed(groom.seed, static_cast<uint64_t>(w)));
    std::vector<Vec3> path, curl;  // global skeleton; an imported wisp's curl about it
    Vec3 normal;                   // the root frame's u hint
    double seg = 0.0;
    if (imported != nullptr) {
      // Imported: the mean strand split as a generated wisp is, into a
      // smooth global skeleton and the curl the local one carries.
      const std::vector<Vec3> mean(
          imported->skeleton.begin() + static_cast<ptrdiff_t>(w) * m.nnode,
          imported->skeleton.begin() + static_cast<ptrdiff_t>(w + 1) * m.nnode);
      path = SmoothPath(mean);
      curl.resize(m.nnode);
      for (int i = 0; i < m.nnode; ++i) curl[i] = mean[i] - path[i];
      normal = (mean[1] - mean[0]).normalized().unitOrthogonal();  // any u across the root
      m.section[w] = Classify(HeadUnit(body, path[0]).normalized());
      for (int i = 0; i < m.nnode; ++i) m.dry_radius[m.Node(w, i)] = imported->radius[m.Node(w, i)];
    } else {
      // Root: on the ellipsoid surface, lifted by the dry radius so that the
      // root's capsule starts outside the head.
      const Vec3 q = scalp[w];
      Vec3 surface = body.head_center + q.cwiseProduct(body.head_radii);
      // A mesh head's scalp: the point of its box's ellipsoid moved onto
      // the mesh down the field's gradient (three steps settle it).
      for (int k = 0; k < (body.head_mesh != nullptr ? 3 : 0); ++k)
        surface -= HeadSignedDistance(rest, surface, &normal) * normal;
      HeadSignedDistance(rest, surface, &normal);
      const Vec3 root = surface + normal * clearance;
      m.section[w] = Classify(q);
      const double length = groom.length * (1.0 + groom.length_jitter * rng.Uniform(-1.0, 1.0));
      seg = length / (m.nnode - 1);
      path = CombPath(rest, root, normal, seg, m.nnode, clearance, rng);
    }
    m.root_position[w] = path[0];
    const int base = m.Node(w, 0);
    for (int i = 0; i < m.nnode; ++i) m.rest_position[base + i] = path[i];

    // Curl or wave as a 2-D offset o(s) in each segment's (u, v) plane; the
    // local segment is the global one plus the chord o_i - o_(i-1). An
    // imported wisp's chord is its curl's, in the segment's plane.
    const double phase = imported ? 0.0 : rng.Uniform(0.0, 2.0 * kPi);
    const double wave_dir = imported ? 0.0 : rng.Uniform(0.0, 2.0 * kPi);
    const double radius =
        imported ? 0.0 : groom.curl_radius * (1.0 + 0.15 * rng.Uniform(-1.0, 1.0));
    auto offset = [&](int i) -> Eigen::Vector2d {
      const double s = i * seg;
      const double ramp = std::min(1.0, s / (1.5 * seg + 1e-12));  // curls start below the root
      const double a = 2.0 * kPi * s / groom.curl_period + phase;
      switch (groom.style) {
        case HairStyle::kStraight:
          return Eigen::Vector2d::Zero();
        case HairStyle::kWavy:
          return radius * ramp * std::sin(a) *
                 Eigen::Vector2d(std::cos(wave_dir), std::sin(wave_dir));
        case HairStyle::kCurly:
          return radius * ramp * Eigen::Vector2d(std::cos(a), std::sin(a));
      }
      return Eigen::Vector2d::Zero();
    };
    // Rest frames (the root frame's tangent is the first segment's
    // direction) and each segment's rest lengths, style and bend.
    auto set_rest = [&] {
      for (int i = 0; i < m.nnode; ++i) path[i] = m.rest_position[base + i];
      const Vec3 t1 = (path[1] - path[0]).normalized();
      m.root_frame[w] = MakeFrame(t1, normal);
      ComputeWispFrames(m, HeadPose{}, w, m.rest_position.data(), frames.data());
      for (int i = 1; i < m.nnode; ++i) {
        const int n = base + i;
        const Vec3 c3 = imported != nullptr ? Vec3(curl[i] - curl[i - 1]) : Vec3::Zero();
        const Eigen::Vector2d chord =
            imported != nullptr ? Eigen::Vector2d(c3.dot(frames[i].u), c3.dot(frames[i].v))
                                : Eigen::Vector2d(offset(i) - offset(i - 1));
        const double dg = (path[i] - path[i - 1]).norm();
        const double d = chord.norm();
        m.rest_global_length[n] = dg;
        m.local_length[n] = std::sqrt(dg * dg + d * d);
        const double psi = d > 0.0 ? std::atan2(chord.y(), chord.x()) : 0.0;
        m.style_dir[n] = Eigen::Vector2d(std::cos(psi), std::sin(psi));
        const Frame& parent = frames[i - 1];
        const Vec3 t = frames[i].t;
        m.rest_bend_frame[n] =
            RestBendFrame(Vec3(t.dot(parent.t), t.dot(parent.u), t.dot(parent.v)));
      }
    };
    set_rest();
    if (imported != nullptr && LiftOffBody(rest, w, &m)) set_rest();

    // Masses (heavier near the root) and stiffnesses (stiffer near the root),
    // both per strand times the strands of the wisp at the node (an
    // imported wisp's shorter strands end before its tip).
    const std::vector<int> cover = StrandsAtNodes(m, imported, w);
    for (int i = 0; i < m.nnode; ++i) {
      const int n = base + i;
      const double n_strands = cover[i];
      const double s = static_cast<double>(i) / (m.nnode - 1);  // 0 root .. 1 tip
      double carried = 0.0;
      if (i > 0) carried += 0.5 * m.local_length[n];
      if (i + 1 < m.nnode) carried += 0.5 * m.local_length[n + 1];
      m.dry_mass[n] =
          n_strands * strand_linear_density * carried * Lerp(material.root_mass_factor, 1.0, s);
      m.drag[n] = material.air_drag * RestSpan(m, n);
      if (i > 0) {
        const double sb = static_cast<double>(i - 1) / std::max(1, m.nnode - 2);
        m.bend_stiffness[n] =
            n_strands * material.bend_stiffness * Lerp(material.root_bend_factor, 1.0, sb);
        m.stretch_stiffness[n] = n_strands * material.stretch_stiffness;
      }
    }

    if (imported != nullptr) {
      for (int k = 0; k < m.nstrand; ++k) {
        const size_t sk = static_cast<size_t>(w) * m.nstrand + k;
        m.strand_offset[sk] = Eigen::Vector2d::Zero();  // unused: strand_node_offset
        m.strand_color[sk] = imported->strand_color[sk];
      }
      m.color[w] = m.strand_color[static_cast<size_t>(w) * m.nstrand];
      continue;
    }
    // Rendered strands: seeded offsets uniform in the unit disk, albedo jitter.
    for (int k = 0; k < m.nstrand; ++k) {
      const double r = std::sqrt(rng.Uniform()), a = rng.Uniform(0.0, 2.0 * kPi);
      const size_t sk = static_cast<size_t>(w) * m.nstrand + k;
      m.strand_offset[sk] = Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
      const double j = 1.0 + groom.color_jitter * rng.Uniform(-1.0, 1.0);
      m.strand_color[sk] = (groom.color * j).cwiseMin(1.0);
    }
    m.color[w] = groom.color;
  }
  if (imported != nullptr) {
    m.strand_node_offset = ImportedStrandOffsets(m, *imported);
  } else {
    m.strand_wander.resize(m.strand_offset.size());
    for (size_t sk = 0; sk < m.strand_wander.size(); ++sk)
      m.strand_wander[sk] = SeedStrandWander(groom.seed, sk, m.nnode);
  }
  m.child = SeedChildStrands(m);
  RestHairDensity(m, &m.rest_density, &m.rest_field);
  *out = std::move(m);
  return Status::Ok();
}

}  // namespace hairsim

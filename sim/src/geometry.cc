#include "hairsim/sim/geometry.h"

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/thread_pool.h"
#include "skeleton.h"

namespace hairsim {

namespace {

// Bundles (decision): kBundlePasses Jacobi passes, each moving every bonded
// node toward the mean of its partners by kBundlePull of the way (scaled
// by the fixative of the bond's weaker side; half that for its neighbours
// along the wisp), so bonded wisps gather into one bundle; a treated
// wisp's strands lie within (1 - kBundleTighten g) of its radius.
constexpr int kBundlePasses = 4;
constexpr double kBundlePull = 1.0;
constexpr double kBundleTighten = 0.35;

// Per node: how far bonds move the drawn skeleton, m (zero without bonds).
void BundleShifts(const HairModel& m, const HairState& s, std::vector<Vec3>* shift) {
  const int nn = m.NodeCount();
  shift->assign(nn, Vec3::Zero());
  if (s.bonds.empty()) return;
  std::vector<Vec3> pull(nn);
  std::vector<int> count(nn);
  for (int pass = 0; pass < kBundlePasses; ++pass) {
    std::fill(pull.begin(), pull.end(), Vec3::Zero());
    std::fill(count.begin(), count.end(), 0);
    for (const Bond& b : s.bonds) {  // in bond order: deterministic
      const double g = std::min({s.fixative[b.a], s.fixative[b.b], 1.0});
      const Vec3 d =
          0.5 * kBundlePull * g * ((s.local[b.b] + (*shift)[b.b]) - (s.local[b.a] + (*shift)[b.a]));
      pull[b.a] += d;
      pull[b.b] -= d;
      ++count[b.a];
      ++count[b.b];
    }
    for (int n = 0; n < nn; ++n) {
      if (count[n] == 0) continue;
      const Vec3 p = pull[n] / count[n];
      const int i = n % m.nnode;
      (*shift)[n] += p;
      if (i > 1) (*shift)[n - 1] += 0.5 * p;  // the root stays where it grows
      if (i + 1 < m.nnode) (*shift)[n + 1] += 0.5 * p;
    }
  }
}

// A generated strand's control points (ctrl[1..nn], ends left to the
// caller) about the skeleton L: its offset o in the cross-section frames,
// scaled by the radius, with its wander and frizz.
void WanderingStrand(const Vec3* L, const Frame* cross, const double* radius, const double* frizz,
                     int nn, const Eigen::Vector2d& o, StrandWander wander, Vec3* ctrl) {
  for (int i = 0; i < nn; ++i, wander.Next()) {
    const double a = radius[i] * (o.x() + kStrandJitter * wander.x.real());
    const double b = radius[i] * (o.y() + kStrandJitter * wander.y.imag());
    const double f = frizz[i] * wander.frizz_scale;
    ctrl[i + 1] = L[i] + (a + f * wander.frizz.real()) * cross[i].u +
                  (b + f * wander.frizz.imag()) * cross[i].v;
  }
}

// The neighbours' share of wisp w's children at each of its nodes (nn
// values into `fade`): (1 - u / span)^2, gone past span (kChildSpanDry/Wet).
void ChildFade(const HairModel& m, const HairState& s, int w, double* fade) {
  const int base = m.Node(w, 0);
  for (int i = 0; i < m.nnode; ++i) {
    const double u = static_cast<double>(i) / (m.nnode - 1);
    const double clump = std::min(std::max(s.wetness[base + i], s.fixative[base + i]), 1.0);
    const double span = kChildSpanDry + (kChildSpanWet - kChildSpanDry) * clump;
    fade[i] = u < span ? (1.0 - u / span) * (1.0 - u / span) : 0.0;
  }
}

// Child c of wisp w's skeleton (nn points): the own wisp's drawn skeleton
// with the neighbours' shares, times `fade` (ChildFade).
void ChildSkeleton(const HairModel& m, const std::vector<Vec3>& drawn, int w, const double* fade,
                   const ChildStrand& c, Vec3* out) {
  const int base = m.Node(w, 0);
  const int a = m.Node(c.neighbour[0], 0), b = m.Node(c.neighbour[1], 0);
  for (int i = 0; i < m.nnode; ++i) {
    const double k = fade[i];
    const Vec3& own = drawn[base + i];
    out[i] = own + k * (c.weight.x() * (drawn[a + i] - own) + c.weight.y() * (drawn[b + i] - own));
  }
}

}  // namespace

void BuildStrandGeometry(const HairModel& model, const HairState& state, int subdivisions,
                         ThreadPool* pool, StrandGeometry* out, bool children,
                         const std::vector<int>* wisp_stride) {
  subdivisions = std::max(1, subdivisions);
  const int nn = model.nnode;
  const int vps = (nn - 1) * subdivisions + 1;
  const int nchild = children ? model.nchild : 0;
  const int per_wisp = model.nstrand + nchild;
  out->strand_count = model.nwisp * per_wisp;
  out->strands_per_wisp = per_wisp;
  out->children_per_wisp = nchild;
  out->verts_per_strand = vps;
  const size_t nv = static_cast<size_t>(out->strand_count) * vps;
  out->position.resize(nv * 3);
  out->wetness.resize(nv);
  out->radius.assign(out->strand_count, static_cast<float>(model.material.strand_radius));
  out->color.resize(static_cast<size_t>(out->strand_count) * 3);

  // The uniform Catmull-Rom weights of p0..p3 at t = j / subdivisions.
  std::vector<double> basis(4 * (subdivisions + 1));
  for (int j = 0; j <= subdivisions; ++j) {
    const double t = static_cast<double>(j) / subdivisions, t2 = t * t, t3 = t2 * t;
    basis[4 * j + 0] = 0.5 * (-t + 2.0 * t2 - t3);
    basis[4 * j + 1] = 0.5 * (2.0 - 5.0 * t2 + 3.0 * t3);
    basis[4 * j + 2] = 0.5 * (t + 4.0 * t2 - 3.0 * t3);
    basis[4 * j + 3] = 0.5 * (-t2 + t3);
  }
  // The drawn skeletons (local, moved by the bundles), read across wisps
  // by the children.
  std::vector<Vec3> drawn;
  BundleShifts(model, state, &drawn);
  for (int n = 0; n < model.NodeCount(); ++n) drawn[n] += state.local[n];
  ParallelFor(pool, model.nwisp, [&](int begin, int end, int) {
    std::vector<Frame> cross(nn);
    std::vector<Vec3> ctrl(nn + 2), child(nn);
    std::vector<double> radius(nn), frizz(nn), fade(nn);
    // Strand sk (index in the geometry) from ctrl[1..nn]: reflected ends,
    // then the curve and the wisp's wetness at every vertex.
    auto emit = [&](size_t sk, int base, const Vec3& color) {
      ctrl[0] = 2.0 * ctrl[1] - ctrl[2];  // reflected end points
      ctrl[nn + 1] = 2.0 * ctrl[nn] - ctrl[nn - 1];
      for (int a = 0; a < 3; ++a) out->color[sk * 3 + a] = static_cast<float>(color[a]);
      size_t vi = sk * vps;
      for (int i = 0; i < nn - 1; ++i)
        for (int j = 0; j < subdivisions || (i == nn - 2 && j == subdivisions); ++j, ++vi) {
          const double* b = &basis[4 * j];
          const Vec3 p =
              b[0] * ctrl[i] + b[1] * ctrl[i + 1] + b[2] * ctrl[i + 2] + b[3] * ctrl[i + 3];
          for (int a = 0; a < 3; ++a) out->position[vi * 3 + a] = static_cast<float>(p[a]);
          const double t = static_cast<double>(j) / subdivisions;
          out->wetness[vi] =
              static_cast<float>(Lerp(state.wetness[base + i], state.wetness[base + i + 1], t));
        }
    };
    for (int w = begin; w < end; ++w) {
      const int base = model.Node(w, 0);
      for (int i = 0; i < nn; ++i) {
        const int n = base + i;
        radius[i] = state.radius[n] * (1.0 - kBundleTighten * std::min(state.fixative[n], 1.0));
        const double u = static_cast<double>(i) / (nn - 1);
        frizz[i] = kStrandFrizz * u * u * (1.0 - state.wetness[n]);
      }
      const Vec3* L = &drawn[base];
      CrossSectionFrames(state.frame[base], L, nn, cross.data());
      const int stride = wisp_stride != nullptr ? std::max(1, (*wisp_stride)[w]) : 1;
      for (int k = 0; k < model.nstrand; ++k) {
        const size_t sm = static_cast<size_t>(w) * model.nstrand + k;  // the model's strand
        const size_t sk = static_cast<size_t>(w) * per_wisp + k;
        if (k % stride != 0) {
          out->radius[sk] = 0.0f;
          continue;
        }
        if (!model.strand_node_offset.empty()) {
          // An imported strand: its own offset at every node, (t, u, v),
          // up to its tip (NaN past it: the rest of its points stay there).
          const float* o = &model.strand_node_offset[sm * nn * 3];
          const bool empty = std::isnan(o[0]);  // a slot its wisp does not fill
          if (empty) out->radius[sk] = 0.0f;
          for (int i = 0; i < nn; ++i, o += 3)
            ctrl[i + 1] = empty ? L[i]
                          : std::isnan(o[0])
                              ? ctrl[i]
                              : L[i] + radius[i] * (o[0] * cross[i].t + o[1] * cross[i].u +
                                                    o[2] * cross[i].v);
        } else {
          WanderingStrand(L, cross.data(), radius.data(), frizz.data(), nn, model.strand_offset[sm],
                          model.strand_wander[sm], ctrl.data());
        }
        emit(sk, base, model.strand_color[sm]);
      }
      if (nchild > 0 && stride == 1) ChildFade(model, state, w, fade.data());
      for (int k = 0; k < nchild; ++k) {
        if (stride > 1) {  // children are drawn only where every strand is
          out->radius[static_cast<size_t>(w) * per_wisp + model.nstrand + k] = 0.0f;
          continue;
        }
        const ChildStrand& c = model.child[static_cast<size_t>(w) * model.nchild + k];
        ChildSkeleton(model, drawn, w, fade.data(), c, child.data());
        WanderingStrand(child.data(), cross.data(), radius.data(), frizz.data(), nn, c.offset,
                        c.wander, ctrl.data());
        emit(static_cast<size_t>(w) * per_wisp + model.nstrand + k, base, c.color);
      }
    }
  });
}

}  // namespace hairsim

#include "hair_volume.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/thread_pool.h"

namespace hairsim {
namespace {

// The grid: cells of at least kCellPerRadius mean dry wisp radii, at most
// kMaxCells along the hair's longest extent (the cell grows for larger
// hair), one empty cell around the hair. A push is at most kMaxPush cells.
constexpr double kCellPerRadius = 2.0;
constexpr double kMaxCells = 32.0;
constexpr double kMaxPush = 0.5;

bool IsRoot(const HairModel& m, int n) {
  return n % m.nnode == 0;
}

// Fits the grid to the points' bounds (see kCellPerRadius) with every cell
// zero, clearing only the cells the last splat touched. Points that are not finite (a diverging
// step, which the step then undoes) do not count, nor do bounds too wide to subtract.
void Fit(const HairModel& m, const std::vector<Vec3>& x, VolumeGrid* g) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (const Vec3& q : x) {
    if (!q.allFinite()) continue;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (!(hi - lo).allFinite() || (hi - lo).minCoeff() < 0.0) lo = hi = Vec3::Zero();
  const double mean_radius =
      std::accumulate(m.dry_radius.begin(), m.dry_radius.end(), 0.0) / m.dry_radius.size();
  const double extent = (hi - lo).maxCoeff();
  g->cell = std::max({kCellPerRadius * mean_radius, extent / (kMaxCells - 2), 1e-4});
  g->origin = lo - Vec3::Constant(g->cell);
  const Vec3 n = ((hi - lo) / g->cell).array().ceil() + 2.0;
  g->nx = std::max(2, static_cast<int>(n.x()));
  g->ny = std::max(2, static_cast<int>(n.y()));
  g->nz = std::max(2, static_cast<int>(n.z()));
  // Every cell but the last splat's is zero, so zeroing those zeroes the
  // grid, whatever its size was; a resize then adds zero cells.
  for (int c : g->touched) g->cells[c] = VolumeGrid::Cell{};
  g->touched.clear();
  g->cells.resize(static_cast<size_t>(g->nx) * g->ny * g->nz);
}

// Trilinear stencil of a point over the cell centres: the lower corner
// (i, j, k) and the fractions toward the upper one, in [0, 1].
struct Stencil {
  int i, j, k;
  double fx, fy, fz;
};

template <class Grid>
Stencil At(const Grid& g, const Vec3& p) {
  const Vec3 q = (p - g.origin) * (1.0 / g.cell) - Vec3::Constant(0.5);
  // c clamped to [0, n - 1] first (NaN to 0), so the cast is defined.
  auto axis = [](double c, int n, int* i, double* f) {
    c = c >= 0.0 ? std::min(c, n - 1.0) : 0.0;
    *i = std::min(static_cast<int>(c), n - 2);
    *f = std::min(c - *i, 1.0);
  };
  Stencil s;
  axis(q.x(), g.nx, &s.i, &s.fx);
  axis(q.y(), g.ny, &s.j, &s.fy);
  axis(q.z(), g.nz, &s.k, &s.fz);
  return s;
}

// Calls f(cell, weight, dweight/dx, dweight/dy, dweight/dz) for the eight
// corners of the stencil; weights sum to 1, derivatives are per cell.
template <class Grid, class F>
void ForCorners(const Grid& g, const Stencil& s, F&& f) {
#pragma GCC unroll 8
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const double wx = di ? s.fx : 1 - s.fx, wy = dj ? s.fy : 1 - s.fy, wz = dk ? s.fz : 1 - s.fz;
    const double sx = di ? 1 : -1, sy = dj ? 1 : -1, sz = dk ? 1 : -1;
    f(g.Index(s.i + di, s.j + dj, s.k + dk), wx * wy * wz, sx * wy * wz, wx * sy * wz,
      wx * wy * sz);
  }
}

// The field's density at head-frame point p, trilinear over its cell
// centres (the nearest edge value outside).
double SampleRest(const HairModel::DensityField& f, const Vec3& p) {
  double rho = 0.0;
  ForCorners(f, At(f, p),
             [&](int c, double w, double, double, double) { rho += w * f.density[c]; });
  return rho;
}

}  // namespace

void RestHairDensity(const HairModel& m, double* rest_density,
                     HairModel::DensityField* rest_field) {
  *rest_density = 0.0;
  *rest_field = HairModel::DensityField{};
  if (m.NodeCount() == 0) return;
  VolumeGrid g;
  Fit(m, m.rest_position, &g);
  for (int n = 0; n < m.NodeCount(); ++n) {
    if (IsRoot(m, n)) continue;
    ForCorners(g, At(g, m.rest_position[n]), [&](int c, double w, double, double, double) {
      g.cells[c].mass_momentum[0] += w * m.dry_mass[n];
    });
  }
  // The rest state's pose is the identity: its world frame is the head's.
  const double volume = g.cell * g.cell * g.cell;
  rest_field->origin = g.origin;
  rest_field->cell = g.cell;
  rest_field->nx = g.nx, rest_field->ny = g.ny, rest_field->nz = g.nz;
  rest_field->density.resize(g.cells.size());
  for (size_t c = 0; c < g.cells.size(); ++c)
    rest_field->density[c] = static_cast<float>(g.cells[c].mass() / volume);
  // Each node's density, sorted; the one that 90% of the mass lies below.
  std::vector<std::pair<double, double>> at;  // (density, mass)
  for (int n = 0; n < m.NodeCount(); ++n) {
    if (IsRoot(m, n)) continue;
    at.emplace_back(SampleRest(*rest_field, m.rest_position[n]), m.dry_mass[n]);
  }
  if (at.empty()) return;
  std::sort(at.begin(), at.end());
  double total = 0.0;
  for (const auto& a : at) total += a.second;
  double below = 0.0;
  *rest_density = at.back().first;
  for (const auto& a : at) {
    below += a.second;
    if (below >= 0.9 * total) {
      *rest_density = a.first;
      break;
    }
  }
}

VolumeStats ResolveHairVolume(const HairModel& m, double h, const std::vector<Vec3>& x_start,
                              ThreadPool* pool, VolumeGrid* g, HairState* s) {
  VolumeStats stats;
  const int nn = m.NodeCount();
  if (nn == 0) return stats;
  const MaterialDef& p = m.material;
  Fit(m, s->x, g);
  g->velocity.resize(nn);
  const double inv_h = 1.0 / h;
  for (int n = 0; n < nn; ++n) g->velocity[n] = (s->x[n] - x_start[n]) * inv_h;
  // Splat, in node order (the sums' order is fixed): mass, momentum, and
  // the mass-weighted friction rate and wetness.
  for (int n = 0; n < nn; ++n) {
    if (IsRoot(m, n)) continue;
    const double mass = s->mass[n];
    const double rate = p.volume_friction + p.volume_friction_wet * s->wetness[n] +
                        p.volume_friction_fixative * s->fixative[n];
    const Vec3& v = g->velocity[n];
    const Eigen::Vector4d one_v(1.0, v.x(), v.y(), v.z());
    const Eigen::Vector2d rate_wet(rate, s->wetness[n]);
    ForCorners(*g, At(*g, s->x[n]), [&](int c, double w, double, double, double) {
      VolumeGrid::Cell& cell = g->cells[c];
      const double wm = w * mass;
      if (cell.mass() == 0.0 && wm > 0.0) g->touched.push_back(c);
      cell.mass_momentum += wm * one_v;
      cell.friction_wetness += wm * rate_wet;
    });
  }
  // Each cell with mass on its own: its velocity, its blend over this step,
  // and its density's excess over the target: the larger of the rest
  // density and the rest field at the cell's centre, raised by wetness.
  const double volume = g->cell * g->cell * g->cell;
  const Mat3 to_head = s->head_pose.rotation.conjugate().toRotationMatrix();
  for (int c : g->touched) {
    VolumeGrid::Cell& cell = g->cells[c];
    const double mass = cell.mass();
    stats.grid_mass += mass;
    const double inv_mass = 1.0 / mass;
    cell.mass_momentum.tail<3>() *= inv_mass;
    double& friction = cell.friction_wetness[0];
    friction = 1.0 - std::exp(-h * friction * inv_mass);
    const int i = c % g->nx, j = (c / g->nx) % g->ny, k = c / (g->nx * g->ny);
    const Vec3 centre = g->origin + g->cell * Vec3(i + 0.5, j + 0.5, k + 0.5);
    const double rest = std::max(
        m.rest_density, SampleRest(m.rest_field, to_head * (centre - s->head_pose.position)));
    const double target =
        rest * (1.0 + p.volume_wet_density_gain * cell.friction_wetness[1] * inv_mass);
    cell.excess = target > 0.0 ? std::max(0.0, mass / volume / target - 1.0) : 0.0;
    if (cell.excess > 0.0) ++stats.dense_cells;
  }
  // Gather: each free node blends toward the cells' velocities (the same
  // weights as the splat, so the blend keeps the hair's momentum) and moves
  // down the excess density's gradient.
  ParallelFor(pool, nn, [&](int begin, int end, int) {
    for (int n = begin; n < end; ++n) {
      if (IsRoot(m, n)) continue;
      const Vec3 v = g->velocity[n];
      Vec3 dv = Vec3::Zero(), grad = Vec3::Zero();
      ForCorners(*g, At(*g, s->x[n]), [&](int c, double w, double gx, double gy, double gz) {
        const VolumeGrid::Cell& cell = g->cells[c];
        dv += (w * cell.friction_wetness[0]) * (cell.mass_momentum.tail<3>() - v);
        grad += cell.excess * Vec3(gx, gy, gz);
      });
      Vec3 push = -p.volume_push * g->cell * grad;
      const double limit = kMaxPush * g->cell;
      if (push.norm() > limit) push *= limit / push.norm();
      s->x[n] = x_start[n] + h * (v + dv) + push;
    }
  });
  return stats;
}

}  // namespace hairsim

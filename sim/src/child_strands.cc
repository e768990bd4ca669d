#include "child_strands.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "rng.h"

namespace hairsim {
namespace {

constexpr int kNearest = 6;            // neighbours a child may blend with
constexpr double kReachOfNearest = 3;  // farther than this x the nearest: not a neighbour
constexpr double kNeighbourShare = 2.0 / 3.0;

// Up to kNearest nearest other roots of each root (-1 where fewer), by a
// uniform grid of cells about two root spacings wide: O(n).
std::vector<std::array<int, kNearest>> NearestRoots(const std::vector<Vec3>& roots) {
  const int n = static_cast<int>(roots.size());
  std::vector<std::array<int, kNearest>> out(n);
  for (auto& a : out) a.fill(-1);
  if (n < 2) return out;
  Vec3 lo = roots[0], hi = roots[0];
  for (const Vec3& p : roots) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec3 e = hi - lo;
  // Roots lie on a surface: about half the box's surface per n roots.
  const double area = e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
  const double cell = std::max(2.0 * std::sqrt(area / n), 1e-4);
  auto key = [&](const Vec3& p, int dx, int dy, int dz) {
    const Eigen::Vector3i c = ((p - lo) / cell).cast<int>() + Eigen::Vector3i(dx, dy, dz);
    return (static_cast<int64_t>(c.x()) * 4096 + c.y()) * 4096 + c.z();
  };
  std::unordered_map<int64_t, std::vector<int>> grid;
  for (int i = 0; i < n; ++i) grid[key(roots[i], 0, 0, 0)].push_back(i);
  std::vector<std::pair<double, int>> near;
  for (int i = 0; i < n; ++i) {
    near.clear();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(roots[i], dx, dy, dz));
          if (it == grid.end()) continue;
          for (int j : it->second)
            if (j != i) near.emplace_back((roots[j] - roots[i]).squaredNorm(), j);
        }
    const size_t k = std::min<size_t>(kNearest, near.size());
    std::partial_sort(near.begin(), near.begin() + k, near.end());  // ties by index
    for (size_t j = 0; j < k; ++j)
      if (near[j].first <= kReachOfNearest * kReachOfNearest * near[0].first)
        out[i][j] = near[j].second;
  }
  return out;
}

}  // namespace

StrandWander SeedStrandWander(uint64_t seed, size_t strand, int nnode) {
  Rng rng(MixSeed(seed, 0x5742414eull + strand));
  auto unit = [](double a) { return std::polar(1.0, a); };
  const double per_node = 2.0 * kPi / std::max(1, nnode - 1);  // one cycle over the strand
  StrandWander w;
  w.x = unit(rng.Uniform(0.0, 2.0 * kPi));
  w.y = unit(rng.Uniform(0.0, 2.0 * kPi));
  w.frizz = unit(rng.Uniform(0.0, 2.0 * kPi));
  w.step_x = unit(per_node * rng.Uniform(0.5, 1.5));
  w.step_y = unit(per_node * rng.Uniform(0.5, 1.5));
  w.step_f = unit(per_node * rng.Uniform(2.0, 4.0));
  w.frizz_scale = rng.Uniform(0.3, 1.0);
  return w;
}

std::vector<ChildStrand> SeedChildStrands(const HairModel& m) {
  std::vector<ChildStrand> out(static_cast<size_t>(m.nwisp) * m.nchild);
  if (out.empty()) return out;
  const std::vector<std::array<int, kNearest>> near = NearestRoots(m.root_position);
  const size_t parents = static_cast<size_t>(m.nwisp) * m.nstrand;
  for (int w = 0; w < m.nwisp; ++w) {
    Rng rng(MixSeed(m.groom.seed, 0x4348494c00000000ull + static_cast<uint64_t>(w)));
    const int found = static_cast<int>(
        std::count_if(near[w].begin(), near[w].end(), [](int j) { return j >= 0; }));
    for (int k = 0; k < m.nchild; ++k) {
      const size_t c = static_cast<size_t>(w) * m.nchild + k;
      ChildStrand& ch = out[c];
      // Two different neighbours (the own wisp stands in for missing ones).
      const int a = found > 0 ? static_cast<int>(rng.Uniform() * found) : -1;
      int b = found > 1 ? static_cast<int>(rng.Uniform() * (found - 1)) : -1;
      if (b >= a && b >= 0) ++b;
      ch.neighbour = {a >= 0 ? near[w][a] : w, b >= 0 ? near[w][b] : w};
      double s = rng.Uniform(), t = rng.Uniform();
      if (s + t > 1.0) s = 1.0 - s, t = 1.0 - t;  // uniform in the triangle
      ch.weight = kNeighbourShare * Eigen::Vector2d(s, t);
      const double r = std::sqrt(rng.Uniform()), phi = rng.Uniform(0.0, 2.0 * kPi);
      ch.offset = Eigen::Vector2d(r * std::cos(phi), r * std::sin(phi));
      const double jitter = 1.0 + m.groom.color_jitter * rng.Uniform(-1.0, 1.0);
      // The albedo of a strand of the wisp, jittered again.
      ch.color = (m.strand_color[static_cast<size_t>(w) * m.nstrand + k % m.nstrand] * jitter)
                     .cwiseMin(1.0);
      ch.wander = SeedStrandWander(m.groom.seed, parents + c, m.nnode);
    }
  }
  return out;
}

}  // namespace hairsim

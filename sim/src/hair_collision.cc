// Hair-hair collisions: a uniform grid over local-skeleton sections, then an
// orientation-dependent response (MODEL.md 4).
#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

#include "hairsim/sim/collision.h"
#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/thread_pool.h"

namespace hairsim {
namespace {

constexpr int64_t kCellBias = 1 << 20;

uint64_t CellKey(int64_t ix, int64_t iy, int64_t iz) {
  return (static_cast<uint64_t>(ix + kCellBias) << 42) |
         (static_cast<uint64_t>(iy + kCellBias) << 21) | static_cast<uint64_t>(iz + kCellBias);
}

// Bins every section's box into cells of size `cell` (m): grid->boxes,
// grid->entries sorted by cell then section, and grid->run_start.
void BinSections(const HairModel& model, const HairState& state, double reach, double cell,
                 SectionGrid* grid) {
  const int nn = model.NodeCount();
  const double inv = 1.0 / cell;
  std::vector<SectionGrid::Box>& boxes = grid->boxes;
  boxes.resize(nn);
  Eigen::Vector3i cells_lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i cells_hi = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
  for (int w = 0; w < model.nwisp; ++w)
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(w, i);
      const double r = reach * std::max(state.radius[n], state.radius[n - 1]);
      const Vec3 lo = state.local[n].cwiseMin(state.local[n - 1]).array() - r;
      const Vec3 hi = state.local[n].cwiseMax(state.local[n - 1]).array() + r;
      SectionGrid::Box& b = boxes[n];
      b.min = (lo.array() - 1e-6).cast<float>();  // padded by 1 um against float rounding
      b.max = (hi.array() + 1e-6).cast<float>();
      for (int k = 0; k < 3; ++k) {
        b.lo[k] = static_cast<int>(std::floor(lo[k] * inv));
        b.hi[k] = static_cast<int>(std::floor(hi[k] * inv));
      }
      cells_lo = cells_lo.cwiseMin(b.lo);
      cells_hi = cells_hi.cwiseMax(b.hi);
    }
  // Entries go in in section order. Where the cells in use fit a dense
  // block (always, unless hair flies far apart), a cell's key is its index
  // in the block, x-major like CellKey, and a counting sort by key, which
  // keeps the section order within a cell, replaces the comparison sort.
  const Eigen::Matrix<int64_t, 3, 1> extent =
      (cells_hi.cast<int64_t>() - cells_lo.cast<int64_t>()).array() + 1;
  const double block = static_cast<double>(extent.x()) * extent.y() * extent.z();
  const bool dense = (cells_lo.array() <= cells_hi.array()).all() && block <= 8.0 * nn + 65536.0;
  auto key = [&](int x, int y, int z) -> uint64_t {
    if (!dense) return CellKey(x, y, z);
    return static_cast<uint64_t>(((x - int64_t{cells_lo.x()}) * extent.y() + (y - cells_lo.y())) *
                                     extent.z() +
                                 (z - cells_lo.z()));
  };
  grid->entries.clear();
  for (int w = 0; w < model.nwisp; ++w)
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(w, i);
      const SectionGrid::Box& b = boxes[n];
      for (int x = b.lo.x(); x <= b.hi.x(); ++x)
        for (int y = b.lo.y(); y <= b.hi.y(); ++y)
          for (int z = b.lo.z(); z <= b.hi.z(); ++z)
            grid->entries.push_back({key(x, y, z), n,
                                     (x == b.lo.x()) | (y == b.lo.y()) << 1 | (z == b.lo.z()) << 2 |
                                         (i <= kRootSectionsWithoutHairContact) << 3});
    }
  if (dense) {
    std::vector<int>& start = grid->cell_start;
    start.assign(static_cast<size_t>(block) + 1, 0);
    for (const auto& e : grid->entries) ++start[e.cell + 1];
    for (size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    grid->sorted.resize(grid->entries.size());
    for (const auto& e : grid->entries) grid->sorted[start[e.cell]++] = e;
    grid->entries.swap(grid->sorted);
  } else {
    std::sort(grid->entries.begin(), grid->entries.end(), [](const auto& a, const auto& b) {
      return a.cell != b.cell ? a.cell < b.cell : a.section < b.section;
    });
  }
  // Runs of entries sharing a cell.
  std::vector<int>& run_start = grid->run_start;
  run_start.clear();
  for (int k = 0; k < static_cast<int>(grid->entries.size()); ++k)
    if (k == 0 || grid->entries[k].cell != grid->entries[k - 1].cell) run_start.push_back(k);
  run_start.push_back(static_cast<int>(grid->entries.size()));
}

}  // namespace

void FindSectionPairs(const HairModel& model, const HairState& state, double reach,
                      SectionGrid* grid, ThreadPool* pool, std::vector<SectionPair>* pairs) {
  pairs->clear();
  // Cell size: the largest section's inflated extent, so a section spans at
  // most two cells per axis.
  double cell = 1e-3;
  for (int w = 0; w < model.nwisp; ++w)
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(w, i);
      const double r = reach * std::max(state.radius[n], state.radius[n - 1]);
      cell = std::max(cell, (state.local[n] - state.local[n - 1]).cwiseAbs().maxCoeff() + 2 * r);
    }
  if (!std::isfinite(cell)) return;
  BinSections(model, state, reach, cell, grid);
  // Dense hair of thin sections (thousands of wisps of a strand or two)
  // crowds thousands of boxes into each cell, and the candidates grow with
  // the square: there, cells a third of the size cut them more than the
  // extra entries cost (every-strand on one thread: 1.9 -> 1.6 s a frame).
  // Figure 5 (50-90 a cell) keeps the first binning.
  if (grid->entries.size() > 500 * (grid->run_start.size() - 1))
    BinSections(model, state, reach, cell / 3.0, grid);
  const std::vector<int>& run_start = grid->run_start;
  const std::vector<SectionGrid::Box>& boxes = grid->boxes;
  const int nruns = static_cast<int>(run_start.size()) - 1;
  const int chunks = pool != nullptr ? pool->threads() : 1;
  grid->per_chunk.resize(chunks);
  for (auto& c : grid->per_chunk) c.clear();

  // Per entry, in entry order: inflated bounds, wisp and flags (see Entry).
  // A pair is reported only in the first cell both boxes share: the cell
  // that is, on every axis, the first of at least one of the two boxes
  // ((fa | fb) & 7 == 7).
  const size_t ne = grid->entries.size();
  for (auto* v :
       {&grid->min_x, &grid->min_y, &grid->min_z, &grid->max_x, &grid->max_y, &grid->max_z})
    v->resize(ne);
  grid->wisp.resize(ne);
  grid->flags.resize(ne);
  const int nnode = model.nnode;
  for (size_t k = 0; k < ne; ++k) {
    const int n = grid->entries[k].section;
    const SectionGrid::Box& b = boxes[n];
    grid->min_x[k] = b.min.x(), grid->min_y[k] = b.min.y(), grid->min_z[k] = b.min.z();
    grid->max_x[k] = b.max.x(), grid->max_y[k] = b.max.y(), grid->max_z[k] = b.max.z();
    grid->wisp[k] = n / nnode;
    grid->flags[k] = grid->entries[k].flags;
  }
  grid->keep.resize(chunks);
  ParallelFor(pool, nruns, [&](int begin, int end, int chunk) {
    std::vector<SectionPair>& out = grid->per_chunk[chunk];
    std::vector<uint8_t>& keep = grid->keep[chunk];
    const float *x0 = grid->min_x.data(), *y0 = grid->min_y.data(), *z0 = grid->min_z.data();
    const float *x1 = grid->max_x.data(), *y1 = grid->max_y.data(), *z1 = grid->max_z.data();
    const int *wisp = grid->wisp.data(), *flags = grid->flags.data();
    for (int run = begin; run < end; ++run) {
      const int k0 = run_start[run], k1 = run_start[run + 1];
      keep.assign(static_cast<size_t>(k1 - k0) + 8, 0);
      for (int p = k0; p < k1; ++p) {
        // Every test of the pair in one branch-free pass over the rest of
        // the cell (it vectorises): boxes overlap, different wisps, not both
        // near their roots, and this is the first cell the two share.
        const float px0 = x0[p], py0 = y0[p], pz0 = z0[p], px1 = x1[p], py1 = y1[p], pz1 = z1[p];
        const int pw = wisp[p], pf = flags[p];
        uint8_t* kq = keep.data() - k0;
        for (int q = p + 1; q < k1; ++q) {
          const int any = pf | flags[q], both = pf & flags[q];
          kq[q] = (x0[q] <= px1) & (x1[q] >= px0) & (y0[q] <= py1) & (y1[q] >= py0) &
                  (z0[q] <= pz1) & (z1[q] >= pz0) & (wisp[q] != pw) & ((any & 7) == 7) &
                  ((both & 8) == 0);
        }
        // The survivors, eight flags at a time, get the exact segment test.
        const int a = grid->entries[p].section;
        for (int q8 = p + 1; q8 < k1; q8 += 8) {
          uint64_t word;
          std::memcpy(&word, kq + q8, 8);
          if (k1 - q8 < 8) word &= (uint64_t{1} << (8 * (k1 - q8))) - 1;
          for (; word != 0; word &= word - 1) {
            const int q = q8 + (std::countr_zero(word) >> 3);
            const int b = grid->entries[q].section;
            SectionPair sp;
            sp.a = a;
            sp.b = b;
            ClosestSegmentParams(state.local[a - 1], state.local[a], state.local[b - 1],
                                 state.local[b], &sp.s, &sp.t);
            const Vec3 pa = state.local[a - 1] + sp.s * (state.local[a] - state.local[a - 1]);
            const Vec3 pb = state.local[b - 1] + sp.t * (state.local[b] - state.local[b - 1]);
            sp.distance = (pa - pb).norm();
            const double ra = 0.5 * (state.radius[a] + state.radius[a - 1]);
            const double rb = 0.5 * (state.radius[b] + state.radius[b - 1]);
            if (sp.distance < reach * (ra + rb)) out.push_back(sp);
          }
        }
      }
    }
  });
  for (const auto& c : grid->per_chunk) pairs->insert(pairs->end(), c.begin(), c.end());
}

int ResolveHairContacts(const HairModel& model, const std::vector<SectionPair>& pairs, double dt,
                        HairState* state) {
  const MaterialDef& mat = model.material;
  const int nn = model.NodeCount();
  std::vector<Vec3> dx(nn, Vec3::Zero());
  std::vector<int> count(nn, 0);
  int contacts = 0;
  const auto& L = state->local;
  const auto& V = state->v;
  for (const SectionPair& sp : pairs) {
    const int a = sp.a, b = sp.b;
    const double ra = 0.5 * (state->radius[a] + state->radius[a - 1]);
    const double rb = 0.5 * (state->radius[b] + state->radius[b - 1]);
    const double overlap = ra + rb - sp.distance;
    if (overlap <= 0.0) continue;
    ++contacts;
    const Vec3 pa = L[a - 1] + sp.s * (L[a] - L[a - 1]);
    const Vec3 pb = L[b - 1] + sp.t * (L[b] - L[b - 1]);
    const Vec3 ta = (L[a] - L[a - 1]).normalized(), tb = (L[b] - L[b - 1]).normalized();
    Vec3 n = pa - pb;
    if (sp.distance > 1e-9) {
      n /= sp.distance;
    } else {
      n = ta.cross(tb);
      n = n.squaredNorm() > 1e-12 ? Vec3(n.normalized()) : ta.unitOrthogonal();
    }
    const double c = std::min(1.0, std::abs(ta.dot(tb)));  // 1: parallel, 0: crossing
    const double crossing = std::sqrt(1.0 - c * c);
    // Crossing sections separate; parallel ones mostly slide together.
    const double push = 0.5 * mat.hair_separation * overlap * (0.25 + 0.75 * crossing);
    const Vec3 va = V[a - 1] + sp.s * (V[a] - V[a - 1]);
    const Vec3 vb = V[b - 1] + sp.t * (V[b] - V[b - 1]);
    const Vec3 vrel = va - vb;
    const double vn = vrel.dot(n);
    Vec3 dva = -mat.hair_parallel_damping * c * 0.5 * (vrel - vn * n);
    if (vn < 0.0) dva -= 0.5 * vn * n;  // stop approaching
    // Velocity changes enter as displacements over the step.
    dva *= dt;
    auto add = [&](int node, double weight, const Vec3& d) {
      if (weight <= 0.0) return;
      dx[node] += weight * d;
      ++count[node];
    };
    // Roots are kinematic: a section's near node is a root when the section
    // is its wisp's first (a section's far node never is).
    const Vec3 da = push * n + dva;
    if (a % model.nnode != 1) add(a - 1, 1.0 - sp.s, da);
    add(a, sp.s, da);
    if (b % model.nnode != 1) add(b - 1, 1.0 - sp.t, -da);
    add(b, sp.t, -da);
  }
  // Average the corrections of nodes in several contacts (Jacobi style), so
  // dense hair does not overshoot.
  for (int n = 0; n < nn; ++n)
    if (count[n] > 0) state->x[n] += dx[n] / count[n];
  return contacts;
}

}  // namespace hairsim

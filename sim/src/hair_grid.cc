// Hair-hair collisions, the broad phase (docs/MODEL.md 4): a uniform grid over
// local-skeleton sections, box tests per cell, then the overlapping pairs'
// segment tests in batches. The response is in hair_collision.cc.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <limits>

#include "collision.h"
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

// The batch's pairs, first in single precision: the closest points of the
// two segments, branch-free so it vectorises (ClosestSegmentParams with
// selects), a conservative reject; near-parallel pairs, whose float
// parameters are ill-conditioned, always pass. The survivors get the exact
// test in double precision, also vectorised: ClosestSegmentParams's
// arithmetic operation for operation, with selects for its branches (the
// same bits; degenerate sections, under a nanometre long, call it).
// Appends the pairs closer than reach * (r_a + r_b) to `out`.
void TestPairBatch(const HairState& state, const double* section_radius, double reach, int nb,
                   SectionGrid::PairBatch* batch, std::vector<SectionPair>* out) {
  SectionGrid::PairBatch& B = *batch;
  for (int j = 0; j < nb; ++j) {
    const float ux = B.ux[j], uy = B.uy[j], uz = B.uz[j], vx = B.vx[j], vy = B.vy[j], vz = B.vz[j];
    const float rx = B.rx[j], ry = B.ry[j], rz = B.rz[j];
    const float aa = ux * ux + uy * uy + uz * uz, e = vx * vx + vy * vy + vz * vz;
    const float b = ux * vx + uy * vy + uz * vz, c = ux * rx + uy * ry + uz * rz;
    const float f = vx * rx + vy * ry + vz * rz;
    const float ae = aa * e, denom = ae - b * b;
    const bool parallel = denom <= 1e-4f * ae;  // under ~0.6 degrees apart
    const float s1 = (b * f - c * e) / std::max(denom, 1e-30f);
    float s = std::min(std::max(s1, 0.0f), 1.0f);
    const float t = (b * s + f) / std::max(e, 1e-30f);
    const float tc = std::min(std::max(t, 0.0f), 1.0f);
    const float s2 = std::min(std::max((b * tc - c) / std::max(aa, 1e-30f), 0.0f), 1.0f);
    s = t != tc ? s2 : s;
    const float ex = rx + s * ux - tc * vx, ey = ry + s * uy - tc * vy, ez = rz + s * uz - tc * vz;
    const float lim = B.lim[j];
    B.gap[j] = parallel ? -1.0f : ex * ex + ey * ey + ez * ez - lim * lim;
  }
  int ns = 0;
  for (int j = 0; j < nb; ++j) {
    B.pick[ns] = j;
    ns += B.gap[j] < 0.0f;
  }
  const Vec3* L = state.local.data();
  for (int k = 0; k < ns; ++k) {
    const int a = B.a[B.pick[k]], b = B.b[B.pick[k]];
    for (int c = 0; c < 3; ++c) {
      B.p0[c][k] = L[a - 1][c], B.d1[c][k] = L[a][c] - L[a - 1][c];
      B.q0[c][k] = L[b - 1][c], B.d2[c][k] = L[b][c] - L[b - 1][c];
    }
  }
  auto clamp01 = [](double x) { return std::min(std::max(x, 0.0), 1.0); };
  for (int k = 0; k < ns; ++k) {
    const double d1x = B.d1[0][k], d1y = B.d1[1][k], d1z = B.d1[2][k];
    const double d2x = B.d2[0][k], d2y = B.d2[1][k], d2z = B.d2[2][k];
    const double rx = B.p0[0][k] - B.q0[0][k], ry = B.p0[1][k] - B.q0[1][k],
                 rz = B.p0[2][k] - B.q0[2][k];
    const double aa = d1x * d1x + d1y * d1y + d1z * d1z;
    const double e = d2x * d2x + d2y * d2y + d2z * d2z;
    const double f = d2x * rx + d2y * ry + d2z * rz;
    const double c = d1x * rx + d1y * ry + d1z * rz;
    const double bb = d1x * d2x + d1y * d2y + d1z * d2z, denom = aa * e - bb * bb;
    const double q = (bb * f - c * e) / (denom > 1e-18 ? denom : 1.0);
    const double s0 = denom > 1e-18 ? clamp01(q) : 0.0;
    const double t0 = (bb * s0 + f) / e;
    const double s_lo = clamp01(-c / aa), s_hi = clamp01((bb - c) / aa);
    const double s = t0 < 0.0 ? s_lo : (t0 > 1.0 ? s_hi : s0);
    const double t = t0 < 0.0 ? 0.0 : (t0 > 1.0 ? 1.0 : t0);
    const double ex = (B.p0[0][k] + s * d1x) - (B.q0[0][k] + t * d2x);
    const double ey = (B.p0[1][k] + s * d1y) - (B.q0[1][k] + t * d2y);
    const double ez = (B.p0[2][k] + s * d1z) - (B.q0[2][k] + t * d2z);
    B.s[k] = s, B.t[k] = t;
    B.dist[k] = std::sqrt(ex * ex + ey * ey + ez * ez);
    B.degenerate[k] = (aa <= 1e-18) | (e <= 1e-18);
  }
  for (int k = 0; k < ns; ++k) {
    SectionPair sp;
    const int a = sp.a = B.a[B.pick[k]], b = sp.b = B.b[B.pick[k]];
    sp.s = B.s[k], sp.t = B.t[k], sp.distance = B.dist[k];
    if (B.degenerate[k]) {  // a section under a nanometre long
      ClosestSegmentParams(L[a - 1], L[a], L[b - 1], L[b], &sp.s, &sp.t);
      sp.distance =
          ((L[a - 1] + sp.s * (L[a] - L[a - 1])) - (L[b - 1] + sp.t * (L[b] - L[b - 1]))).norm();
    }
    if (sp.distance < reach * (section_radius[a] + section_radius[b])) out->push_back(sp);
  }
}

}  // namespace

bool FindSectionPairs(const HairModel& model, const HairState& state, double reach,
                      SectionGrid* grid, ThreadPool* pool, std::vector<SectionPair>* pairs,
                      size_t max_pairs) {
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
  if (!std::isfinite(cell)) return true;
  // One binning for all hair: finer cells for dense thin hair (every-strand,
  // ~1,800 boxes a cell) cost more in entries than they save in box tests
  // now that the box pass is a vector loop (docs/PERFORMANCE.md).
  BinSections(model, state, reach, cell, grid);
  const std::vector<int>& run_start = grid->run_start;
  const std::vector<SectionGrid::Box>& boxes = grid->boxes;
  const int nruns = static_cast<int>(run_start.size()) - 1;
  const int threads = pool != nullptr ? pool->threads() : 1;

  // Per section, in single precision, for the reject before the exact test,
  // and its mean radius for the exact one.
  grid->segments.resize(model.NodeCount());
  grid->section_radius.resize(model.NodeCount());
  for (int w = 0; w < model.nwisp; ++w)
    for (int i = 1; i < model.nnode; ++i) {
      const int n = model.Node(w, i);
      const Vec3& p0 = state.local[n - 1];
      const Vec3 d = state.local[n] - p0;
      SectionGrid::Segment& sg = grid->segments[n];
      sg.x = static_cast<float>(p0.x()), sg.y = static_cast<float>(p0.y());
      sg.z = static_cast<float>(p0.z());
      sg.dx = static_cast<float>(d.x()), sg.dy = static_cast<float>(d.y());
      sg.dz = static_cast<float>(d.z());
      // Reach, plus what float rounding of these coordinates can move the
      // closest points by (generous), plus 10 um for the rest.
      const double r = grid->section_radius[n] = 0.5 * (state.radius[n] + state.radius[n - 1]);
      sg.r =
          static_cast<float>(reach * r + 1e-5 + 4e-7 * (p0.cwiseAbs().sum() + d.cwiseAbs().sum()));
    }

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
  // Cells in blocks handed out as threads free up (a few dense cells cost
  // most of the pass, so equal halves would leave a thread idle), each
  // block's pairs in a list of its own, joined in block order: the same
  // pairs in the same order as on one thread.
  constexpr int kBlocks = 32;
  const int block = std::max(1, (nruns + kBlocks - 1) / kBlocks);
  const size_t nblocks = static_cast<size_t>(std::max(0, (nruns + block - 1) / block));
  if (grid->per_block.size() < nblocks) grid->per_block.resize(nblocks);  // kept between steps
  grid->keep.resize(threads);
  grid->batch.resize(threads);
  // Pairs found so far by all blocks, against max_pairs: the total exceeds
  // it exactly when the full pass would, whichever thread sees it first.
  std::atomic<size_t> found{0};
  std::atomic<bool> over{false};
  ParallelForBlocks(pool, nruns, block, [&](int begin, int end, int thread) {
    std::vector<SectionPair>& out = grid->per_block[begin / block];
    out.clear();
    std::vector<uint8_t>& keep = grid->keep[thread];
    SectionGrid::PairBatch& batch = grid->batch[thread];
    const float *x0 = grid->min_x.data(), *y0 = grid->min_y.data(), *z0 = grid->min_z.data();
    const float *x1 = grid->max_x.data(), *y1 = grid->max_y.data(), *z1 = grid->max_z.data();
    const int *wisp = grid->wisp.data(), *flags = grid->flags.data();
    int nb = 0;
    auto flush = [&] {
      const size_t before = out.size();
      TestPairBatch(state, grid->section_radius.data(), reach, nb, &batch, &out);
      nb = 0;
      if (found.fetch_add(out.size() - before, std::memory_order_relaxed) + out.size() - before >
          max_pairs)
        over.store(true, std::memory_order_relaxed);
    };
    auto stop = [&] { return over.load(std::memory_order_relaxed); };
    for (int run = begin; run < end && !stop(); ++run) {
      const int k0 = run_start[run], k1 = run_start[run + 1];
      keep.assign(static_cast<size_t>(k1 - k0) + 8, 0);
      for (int p = k0; p < k1 && !stop(); ++p) {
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
        // The survivors, eight flags at a time, into the batch.
        const int a = grid->entries[p].section;
        const SectionGrid::Segment& sa = grid->segments[a];
        for (int q8 = p + 1; q8 < k1; q8 += 8) {
          uint64_t word;
          std::memcpy(&word, kq + q8, 8);
          if (k1 - q8 < 8) word &= (uint64_t{1} << (8 * (k1 - q8))) - 1;
          for (; word != 0; word &= word - 1) {
            const int q = q8 + (std::countr_zero(word) >> 3);
            const int b = grid->entries[q].section;
            const SectionGrid::Segment& sb = grid->segments[b];
            batch.a[nb] = a, batch.b[nb] = b;
            batch.ux[nb] = sa.dx, batch.uy[nb] = sa.dy, batch.uz[nb] = sa.dz;
            batch.vx[nb] = sb.dx, batch.vy[nb] = sb.dy, batch.vz[nb] = sb.dz;
            batch.rx[nb] = sa.x - sb.x, batch.ry[nb] = sa.y - sb.y, batch.rz[nb] = sa.z - sb.z;
            batch.lim[nb] = sa.r + sb.r;
            if (++nb == SectionGrid::PairBatch::kSize) flush();
          }
        }
      }
    }
    flush();
  });
  if (over) {
    for (size_t k = 0; k < nblocks; ++k) std::vector<SectionPair>().swap(grid->per_block[k]);
    return false;
  }
  // Room to grow: insert() alone reserves exactly what it needs, so a pair
  // count that creeps up would reallocate every step, and fresh pages cost
  // more than the pass that fills them (docs/PERFORMANCE.md).
  size_t total = 0;
  for (size_t k = 0; k < nblocks; ++k) total += grid->per_block[k].size();
  if (pairs->capacity() < total) pairs->reserve(total + total / 2);
  for (size_t k = 0; k < nblocks; ++k)
    pairs->insert(pairs->end(), grid->per_block[k].begin(), grid->per_block[k].end());
  return true;
}

}  // namespace hairsim

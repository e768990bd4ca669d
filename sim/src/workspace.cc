// StepWorkspace's memory: what its scratch holds, and giving it back.
#include <vector>

#include "workspace.h"

namespace hairsim {
namespace {

template <typename T>
size_t Bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
template <typename T>
size_t Bytes(const std::vector<std::vector<T>>& vv) {
  size_t n = vv.capacity() * sizeof(std::vector<T>);
  for (const auto& v : vv) n += Bytes(v);
  return n;
}
template <typename... V>
size_t Sum(const V&... v) {
  return (Bytes(v) + ...);
}

}  // namespace

size_t StepWorkspace::ScratchBytes() const {
  const Scratch& s = *scratch_;
  const SolverScratch& v = s.solver;
  const SectionGrid& g = s.grid;
  const HairContactScratch& c = s.contacts;
  return sizeof(Scratch) +
         Sum(v.force, v.k_diag, v.k_lower, v.d_diag, v.d_lower, v.bond_force, v.bond_k, v.c_inv,
             v.y) +
         Sum(g.boxes, g.entries, g.run_start, g.sorted, g.cell_start, g.min_x, g.min_y, g.min_z,
             g.max_x, g.max_y, g.max_z, g.wisp, g.flags, g.segments, g.section_radius, g.per_block,
             g.keep, g.batch) +
         Sum(c.dx, c.count, c.tangent, c.radius, c.movable, c.pair_da, c.pair_touch) +
         Sum(s.volume.cells, s.volume.touched, s.volume.velocity) +
         Sum(s.pairs, s.contact_normal, s.x_start, s.v_start, s.wetness_start, s.fixative_start);
}

void StepWorkspace::Trim() {
  scratch_ = std::make_unique<Scratch>();
}

}  // namespace hairsim

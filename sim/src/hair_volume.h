// Volumetric hair-hair interaction (docs/MODEL.md 4b), the alternative to
// the paper's pairwise section contacts: the hair's free nodes are splat
// onto a grid that follows the hair's bounds, each node's velocity is
// blended toward the grid's (friction: neighbouring hair moves together),
// and hair denser than the groom at rest is pushed down the density
// gradient (volume: hair keeps its styled spread instead of passing through
// itself). Petrovic, Henne & Anderson 2005; Blender's hair continuum step.
// Internal to the core: Step runs it as its hair_collision stage.
#pragma once

#include <vector>

#include "hairsim/sim/math.h"
#include "hairsim/sim/model.h"

namespace hairsim {

struct HairState;
class ThreadPool;

// Grid scratch of one step, kept between steps.
struct VolumeGrid {
  Vec3 origin = Vec3::Zero();  // corner of cell (0, 0, 0), m
  double cell = 0.0;           // edge, m
  int nx = 0, ny = 0, nz = 0;
  // One cache line a cell. Sums of the splat (mass-weighted), then the
  // cell's own values once finalised. The sums sit side by side so that a
  // node adds its share to a cell in two vector operations, not six.
  struct alignas(64) Cell {
    // Mass (kg) and momentum (kg m/s); once finalised, the mass and the
    // cell's velocity (m/s).
    Eigen::Vector4d mass_momentum = Eigen::Vector4d::Zero();
    // mass x friction rate, once finalised the cell's blend over the step;
    // mass x wetness.
    Eigen::Vector2d friction_wetness = Eigen::Vector2d::Zero();
    double excess = 0;  // relative density excess over the target, >= 0
    double mass() const { return mass_momentum[0]; }
  };
  std::vector<Cell> cells;
  // Cells with mass, in the order the splat reached them; only these are
  // finalised, and zeroed before the next step's splat.
  std::vector<int> touched;
  std::vector<Vec3> velocity;  // per node: the step's velocity, m/s
  int Index(int i, int j, int k) const { return (k * ny + j) * nx + i; }
};

struct VolumeStats {
  int dense_cells = 0;   // cells over their target density
  double grid_mass = 0;  // kg splat onto the grid (the free nodes' mass)
};

// The density (kg/m^3) that 90% of the hair's mass lies below at rest,
// and the hair's density at rest on a grid in the head frame: what
// volumetric interaction lets hair reach before pushing it apart is the
// larger of the two where the hair is.
void RestHairDensity(const HairModel& model, double* rest_density,
                     HairModel::DensityField* rest_field);

// After the solve: blends the velocities the solve implied, (x - x_start)
// / h for every free node, toward the grid's and pushes dense hair apart,
// moving x to x_start + h v. Deterministic whatever the pool's threads: the
// splat runs in node order, the gather reads only.
VolumeStats ResolveHairVolume(const HairModel& model, double h, const std::vector<Vec3>& x_start,
                              ThreadPool* pool, VolumeGrid* grid, HairState* state);

}  // namespace hairsim

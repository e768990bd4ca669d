// The implicit solve: every node's force and Jacobian blocks at the step's
// start, then linearised backward Euler per wisp (docs/MODEL.md 2).
//
// Each wisp's system is block tridiagonal (3x3 blocks): node i couples only
// to i-1 and i+1 through its two segments, so block Thomas elimination
// solves it in O(nnode). Bonds between wisps enter explicitly, with their
// self-stiffness on the diagonal, so wisps solve independently and in
// parallel. Internal to the core.
#pragma once

#include <vector>

#include "hairsim/sim/math.h"

namespace hairsim {

struct HairModel;
struct HairState;
class ThreadPool;

// Per-node blocks of the system, kept between steps (resized by
// AssembleForces).
struct SolverScratch {
  std::vector<Vec3> force;       // total force at step start, N
  std::vector<Mat3> k_diag;      // dF_i/dx_i, N/m
  std::vector<Mat3> k_lower;     // dF_i/dx_(i-1) (= dF_(i-1)/dx_i), N/m
  std::vector<double> d_diag;    // dF_i/dv_i = -d_diag I, N s/m
  std::vector<double> d_lower;   // dF_i/dv_(i-1) = d_lower I, N s/m
  std::vector<Vec3> bond_force;  // N
  std::vector<Mat3> bond_k;      // N/m
  std::vector<Mat3> c_inv;       // Thomas algorithm: inverse of the eliminated diagonal
  std::vector<Vec3> y;           // Thomas algorithm: eliminated right-hand side
  void Resize(int nnode_total);
};

// Forces and Jacobians of every node at the state's start: gravity, air
// drag, length and bending springs, bonds and (with `body`) the one-sided
// body-contact springs.
void AssembleForces(const HairModel& model, const HairState& state, bool body, ThreadPool* pool,
                    SolverScratch* scratch);

// The linearised backward-Euler solve over h (s) from AssembleForces'
// blocks: moves x and v, the roots to the head's target pose, and keeps
// every global segment within its local length.
void SolveImplicit(const HairModel& model, double h, ThreadPool* pool, SolverScratch* scratch,
                   HairState* state);

}  // namespace hairsim

// What StepWorkspace holds for the stages: scratch kept from step to step
// so that no stage allocates fresh pages every step. Nothing here affects
// a result. Internal to the core.
#pragma once

#include <vector>

#include "collision.h"
#include "hair_volume.h"
#include "hairsim/sim/step.h"
#include "solve.h"

namespace hairsim {

struct StepWorkspace::Scratch {
  SolverScratch solver;
  SectionGrid grid;
  HairContactScratch contacts;
  std::vector<SectionPair> pairs;    // touching sections of this step
  VolumeGrid volume;                 // the volumetric interaction's grid
  std::vector<Vec3> contact_normal;  // body contact normal of each node, or zero
  // The state at the step's start, for the velocities and for restoring a
  // step that fails.
  std::vector<Vec3> x_start, v_start;  // m, m/s
  std::vector<double> wetness_start, fixative_start;
};

}  // namespace hairsim

// From simulation to scene: body mesh from the body definition and head
// pose, strands from the simulation's strand geometry.
#pragma once

#include "hairsim/renderer/scene.h"

namespace hairsim {

struct BodyDef;
struct HeadPose;

// Tessellates head (ellipsoid, posed), neck and shoulders (capsules).
BodyMesh MakeBodyMesh(const BodyDef& body, const HeadPose& pose);

}  // namespace hairsim

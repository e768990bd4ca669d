// From simulation to scene: body mesh from the body definition and head
// pose, strands from the simulation's strand geometry.
#pragma once

#include "hairsim/renderer/scene.h"

namespace hairsim {

struct BodyDef;
struct HeadPose;
struct HairModel;
struct HairState;

// Tessellates head (ellipsoid, posed), neck and shoulders (capsules).
BodyMesh MakeBodyMesh(const BodyDef& body, const HeadPose& pose);

// The scene of a session's current state: `strands` (built from it, may be
// null), its body at the head pose, the default light and a front camera.
RenderScene MakeSessionScene(const HairModel& model, const HairState& state,
                             const StrandGeometry* strands);

// The figure-5 camera: three-quarters front, framing long hair blown aside.
Camera Figure5Camera();

}  // namespace hairsim

// From simulation to scene: body mesh from the body definition and head
// pose, strands from the simulation's strand geometry.
#pragma once

#include "hairsim/renderer/scene.h"

namespace hairsim {

struct BodyDef;
struct HeadPose;
struct HairModel;
struct HairState;
class ThreadPool;

// Tessellates head (ellipsoid, posed), neck and shoulders (capsules).
BodyMesh MakeBodyMesh(const BodyDef& body, const HeadPose& pose);

// The scene of a session's current state: `strands` (built from it, may be
// null), its body at the head pose, the default light and a front camera.
RenderScene MakeSessionScene(const HairModel& model, const HairState& state,
                             const StrandGeometry* strands);

// The strand geometry of `state` that `scene`'s view may draw: children
// only where it may draw them (MayDrawChildren), and of a far wisp every
// k-th strand (WispStrides; *wisp_stride is the per-wisp k, a buffer kept
// by the caller).
void BuildViewStrands(const RenderScene& scene, const HairModel& model, const HairState& state,
                      int subdivisions, ThreadPool* pool, std::vector<int>* wisp_stride,
                      StrandGeometry* out);

// The figure-5 camera: three-quarters front, framing long hair blown aside.
Camera Figure5Camera();

}  // namespace hairsim

// A batch job's camera and head paths: keyframes at frames, and the pose
// between them. Frames are fractional here: a step inside frame k ends at
// k - 1 + (j + 1) / steps_per_frame.
#pragma once

#include <vector>

#include "hairsim/renderer/scene.h"
#include "hairsim/sim/body.h"

namespace hairsim {

struct CameraKeyframe {
  int frame = 0;
  Camera camera;
};
struct HeadKeyframe {
  int frame = 0;
  HeadPose pose;
};

// The camera at `frame` from keys sorted by frame (non-empty): between the
// two keys around it, target and field of view linear, the eye round the
// target (direction along the shorter arc, distance linear), up
// normalised from the linear blend; the first key before it, the last
// after it.
Camera CameraAt(const std::vector<CameraKeyframe>& keys, double frame);

// The head at `frame`: at rest at frame -1 (the shot's start), then
// through keys sorted by frame (may be empty: at rest throughout),
// position linear and rotation along the shortest arc; the last key holds.
HeadPose HeadAt(const std::vector<HeadKeyframe>& keys, double frame);

}  // namespace hairsim

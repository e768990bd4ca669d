#include "shot_path.h"

#include <algorithm>

namespace hairsim {

namespace {

// The index i of the first key after `frame` (keys[i].frame > frame) and
// the blend t in [0, 1] from keys[i - 1] to keys[i]; i = 0 or size() past
// either end.
template <typename Key>
size_t Bracket(const std::vector<Key>& keys, double frame, double* t) {
  const auto it = std::upper_bound(keys.begin(), keys.end(), frame,
                                   [](double f, const Key& k) { return f < k.frame; });
  const size_t i = static_cast<size_t>(it - keys.begin());
  *t = 0.0;
  if (i > 0 && i < keys.size())
    *t = (frame - keys[i - 1].frame) / static_cast<double>(keys[i].frame - keys[i - 1].frame);
  return i;
}

}  // namespace

Camera CameraAt(const std::vector<CameraKeyframe>& keys, double frame) {
  double t;
  const size_t i = Bracket(keys, frame, &t);
  if (i == 0) return keys.front().camera;
  if (i == keys.size()) return keys.back().camera;
  const Camera &a = keys[i - 1].camera, &b = keys[i].camera;
  Camera c = a;
  // The eye goes round the target: its direction from the target along the
  // shorter great circle, its distance linearly (a straight line from front
  // to back would pass through the head).
  c.target = a.target + t * (b.target - a.target);
  const Vec3 da = a.eye - a.target, db = b.eye - b.target;
  const double ra = da.norm(), rb = db.norm();
  if (ra < 1e-9 || rb < 1e-9) {  // an eye on its target (refused by the renderer): linear
    c.eye = a.eye + t * (b.eye - a.eye);
  } else {
    const Quat turn = Quat::FromTwoVectors(da, db);
    c.eye = c.target + (Quat::Identity().slerp(t, turn) * da) * ((ra + t * (rb - ra)) / ra);
  }
  const Vec3 up = a.up.normalized() + t * (b.up.normalized() - a.up.normalized());
  c.up = up.norm() > 1e-9 ? up.normalized() : a.up;  // opposite ups: keep the first
  c.fov_y = a.fov_y + t * (b.fov_y - a.fov_y);
  return c;
}

HeadPose HeadAt(const std::vector<HeadKeyframe>& keys, double frame) {
  std::vector<HeadKeyframe> path;
  path.reserve(keys.size() + 1);
  path.push_back({-1, HeadPose{}});
  path.insert(path.end(), keys.begin(), keys.end());
  double t;
  const size_t i = Bracket(path, frame, &t);
  if (i == 0) return path.front().pose;
  if (i == path.size()) return path.back().pose;
  const HeadPose &a = path[i - 1].pose, &b = path[i].pose;
  HeadPose p;
  p.position = a.position + t * (b.position - a.position);
  p.rotation = a.rotation.slerp(t, b.rotation);  // Eigen's slerp takes the shorter arc
  return p;
}

}  // namespace hairsim

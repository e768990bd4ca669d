// Camera maths of the GL backend: view and projection matrices (OpenGL
// conventions: right-handed eye space looking down -z, clip depth [-1, 1]),
// and a mesh's rectangle on screen.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "hairsim/sim/math.h"

namespace hairsim {

using Mat4f = Eigen::Matrix4f;

// World to eye: the eye at `eye` looking at `target`, `up` roughly up.
Mat4f LookAt(const Vec3& eye, const Vec3& target, const Vec3& up);
// Perspective projection: vertical field of view fov_y (rad), width /
// height `aspect`, near and far planes n and f (m).
Mat4f Perspective(double fov_y, double aspect, double n, double f);
// Orthographic projection of the square [-r, r]^2 between depths n and f (m).
Mat4f Ortho(double r, double n, double f);

// Window rectangle (x, y, width, height; pixels, origin bottom left) that
// holds every pixel the mesh `position` (3 floats a vertex) covers in the
// view `vp` of a w x h window, with a pixel to spare: the whole view when a
// vertex is not in front of the eye (clipping could then reach outside the
// vertices' hull).
std::array<int, 4> ScreenBounds(const std::vector<float>& position, const Mat4f& vp, int w, int h);

}  // namespace hairsim

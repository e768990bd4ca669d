// Head meshes made in the tests: a superellipsoid |x/rx|^p + |y/ry|^p +
// |z/rz|^p = 1 (p = 2 an ellipsoid, p = 4 a rounded box, which no ellipsoid
// fits) tessellated by latitude and longitude, wound counter-clockwise
// from outside, as OBJ or PLY text.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "hairsim/sim/math.h"

namespace hairsim::test {

struct TestMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

inline TestMesh Superellipsoid(const Vec3& radii, double p, int rings = 40, int segments = 64) {
  TestMesh m;
  m.vertices.push_back(Vec3(0, radii.y(), 0));
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = kPi * i / rings, ph = 2 * kPi * j / segments;
      const Vec3 u(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      const double s = std::pow(std::pow(std::abs(u.x() / radii.x()), p) +
                                    std::pow(std::abs(u.y() / radii.y()), p) +
                                    std::pow(std::abs(u.z() / radii.z()), p),
                                -1.0 / p);
      m.vertices.push_back(s * u);
    }
  m.vertices.push_back(Vec3(0, -radii.y(), 0));
  auto at = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  const int last = static_cast<int>(m.vertices.size()) - 1;
  // Seen from outside, +Y up and +Z towards the viewer, these go
  // counter-clockwise (azimuth runs from +X to +Z).
  for (int j = 0; j < segments; ++j) m.triangles.push_back({0, at(1, j + 1), at(1, j)});
  for (int i = 1; i < rings - 1; ++i)
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  for (int j = 0; j < segments; ++j)
    m.triangles.push_back({last, at(rings - 1, j), at(rings - 1, j + 1)});
  return m;
}

inline std::string ToObj(const TestMesh& m, double units = 1.0) {
  std::string out = "# a test head\n";
  char line[96];
  for (const Vec3& v : m.vertices) {
    std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", v.x() * units, v.y() * units,
                  v.z() * units);
    out += line;
  }
  for (const auto& t : m.triangles) {
    std::snprintf(line, sizeof line, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    out += line;
  }
  return out;
}

inline std::string ToPly(const TestMesh& m, bool binary) {
  std::string out = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
                    " 1.0\nelement vertex " + std::to_string(m.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face " +
                    std::to_string(m.triangles.size()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
  char line[96];
  for (const Vec3& v : m.vertices) {
    if (binary) {
      const float f[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()),
                          static_cast<float>(v.z())};
      out.append(reinterpret_cast<const char*>(f), sizeof f);
    } else {
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", static_cast<float>(v.x()),
                    static_cast<float>(v.y()), static_cast<float>(v.z()));
      out += line;
    }
  }
  for (const auto& t : m.triangles) {
    if (binary) {
      out += static_cast<char>(3);
      out.append(reinterpret_cast<const char*>(t.data()), 12);
    } else {
      std::snprintf(line, sizeof line, "3 %d %d %d\n", t[0], t[1], t[2]);
      out += line;
    }
  }
  return out;
}

}  // namespace hairsim::test

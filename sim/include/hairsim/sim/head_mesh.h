// A head that is not an ellipsoid: a closed triangle mesh (from an OBJ or
// PLY file) in the head frame, and its signed distance field, a grid of
// distances to the surface (negative inside) that the body's collisions,
// the brush and the roots' placement sample (as TressFX collides hair with
// a voxelised SDF). Neck and shoulders stay capsules.
#pragma once

#include <array>
#include <memory>
#include <string_view>
#include <vector>

#include "hairsim/sim/body.h"
#include "hairsim/sim/groom_import.h"
#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

enum class MeshFormat { kObj, kPly };

inline constexpr size_t kMaxHeadMeshTriangles = 500'000;
inline constexpr size_t kMaxHeadMeshVertices = 500'000;
// Field samples along the mesh's longest side: 3.2 mm apart for a 20 cm
// head, finer than the hair's sections.
inline constexpr int kHeadSdfResolution = 64;

struct HeadMesh {
  std::vector<Vec3> vertices;  // m, head frame (+Y up, facing +Z)
  std::vector<std::array<int, 3>> triangles;
  std::vector<Vec3> normals;  // per vertex: area-weighted mean of its faces', unit

  // The field: size[0] x size[1] x size[2] samples (x fastest), `cell` m
  // apart (the longest side / (kHeadSdfResolution - 1)) from `origin`, the
  // mesh's box widened by `pad` cells (at least 4, and 4 cm); m.
  Vec3 origin = Vec3::Zero();
  double cell = 0.0;
  int pad = 0;
  std::array<int, 3> size{0, 0, 0};
  std::vector<float> distance;

  // Signed distance (m, > 0 outside) at head-frame point q, trilinear in
  // the field, and its gradient's direction in *normal (outward, unit).
  // Outside the field's box, a lower bound on it (exact far off): no
  // contact is missed there, none being within 4 cm.
  double Distance(const Vec3& q, Vec3* normal) const;
  // The box of the vertices.
  Vec3 Min() const, Max() const;
};

// Reads a mesh: OBJ (`v` and `f` lines; faces of more than three vertices
// as fans; v/vt/vn and negative indices) or PLY (ascii or binary
// little-endian: vertex x y z, face list vertex_indices or vertex_index;
// other properties and elements skipped). `scale` metres per unit (0:
// guessed from its extent, GuessMetresPerUnit) and `up` as for hair files.
// Then builds its normals and field. Errors name the line, element or
// index; counts are checked against the bytes before anything is sized.
Status ReadHeadMesh(MeshFormat format, std::string_view bytes, double scale, UpAxis up,
                    HeadMesh* out);

// Builds normals and the field of out's vertices and triangles (validated
// first: indices in range, finite, within 2 m of the origin, at least four
// triangles). The mesh must be closed for inside and outside to mean
// anything; a ray's crossings decide each sample's sign.
Status BuildHeadField(HeadMesh* mesh);

// The body for a mesh head: the head's ellipsoid the mesh's box inscribes
// (for what needs only a rough head: the crown, the ears' height) and the
// default neck and shoulders moved and scaled with it.
BodyDef BodyForHeadMesh(std::shared_ptr<const HeadMesh> mesh);

}  // namespace hairsim

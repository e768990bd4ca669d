// A head that is not an ellipsoid: a closed triangle mesh (from an OBJ or
// PLY file) in the head frame, and its signed distance field, a grid of
// distances to the surface (negative inside) that the body's collisions,
// the brush and the roots' placement sample (as TressFX collides hair with
// a voxelised SDF). Neck and shoulders stay capsules.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "hairsim/sim/body.h"
#include "hairsim/sim/file_frame.h"
#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

enum class MeshFormat { kObj, kPly };

inline constexpr size_t kMaxHeadMeshTriangles = 500'000;
inline constexpr size_t kMaxHeadMeshVertices = 500'000;
// Field samples along the mesh's longest side: 3.2 mm apart for a 20 cm
// head, finer than the hair's sections.
inline constexpr int kHeadSdfResolution = 64;
// The field's exact distances are measured at every sample of each
// triangle's box (two cells wider): at most this many in all. A fine
// 500,000-triangle head takes ~60M; 20,000 triangles each spanning the
// head would take 12G (hours). ~0.1 us each.
inline constexpr uint64_t kMaxHeadFieldWork = 100'000'000;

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
// other properties and elements skipped), its points mapped by `frame` (a
// scale of 0 guessed from its extent, GuessMetresPerUnit; kAuto up taken
// as +Y). Then builds its normals and field. Errors name the line,
// element or index; counts are checked against the bytes before anything
// is sized.
Status ReadHeadMesh(MeshFormat format, std::string_view bytes, const FileFrame& frame,
                    HeadMesh* out);

// A capture's own head, read as ReadHeadMesh does in the scale and up
// axis of its hair (frame->scale > 0, up resolved: GuessHairFrame), then
// turned about +Y to face +Z (its neck behind) and moved so that its head
// (what lies within 25 cm of its top) is centred where the default head
// is. *frame gains those turns and that offset, for the hair to share.
Status PlaceHeadMesh(MeshFormat format, std::string_view bytes, FileFrame* frame, HeadMesh* out);

// Builds normals and the field of out's vertices and triangles (validated
// first: indices in range, finite, within 2 m of the origin, at least four
// triangles). Rays' crossings decide each sample's sign, by a vote that
// holds for a mesh open at its neck or a cut as captures' heads are.
// ResourceExhausted, before any of the work, past kMaxHeadFieldWork.
Status BuildHeadField(HeadMesh* mesh);

// The body for a mesh head: the ellipsoid that the box of its head (what
// lies within 25 cm of its top, not a neck or bust below) inscribes, for
// what needs only a rough head (the crown, the ears' height), and the
// default neck and shoulders moved and scaled with it.
BodyDef BodyForHeadMesh(std::shared_ptr<const HeadMesh> mesh);

}  // namespace hairsim

// libFuzzer: the head-mesh readers (ReadHeadMesh) on any bytes. The first
// byte picks the format (even: OBJ, odd: PLY), the rest is the file. Any
// bytes give a status, never a crash, a hang or an allocation the bytes do
// not hold (ASan's allocation limit catches those); a mesh that reads has
// a field of finite samples whose sign at the mesh's box corner is
// outside.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "hairsim/sim/head_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const hairsim::MeshFormat format =
      data[0] % 2 == 0 ? hairsim::MeshFormat::kObj : hairsim::MeshFormat::kPly;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  hairsim::HeadMesh mesh;
  if (!hairsim::ReadHeadMesh(format, bytes, hairsim::FileFrame{1.0, hairsim::UpAxis::kY}, &mesh)
           .ok())
    return 0;
  for (float d : mesh.distance)
    if (!std::isfinite(d)) std::abort();
  hairsim::Vec3 n;
  const hairsim::Vec3 corner = mesh.origin;  // a field corner: 4 cm and more off the mesh
  if (!(mesh.Distance(corner, &n) > 0.0)) std::abort();
  return 0;
}

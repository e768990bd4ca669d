#include "strand_lighting.h"

#include "float_math.h"

namespace hairsim {
namespace {

// The middles of the n segments of vertices (x, y, z) in the light's window
// coordinates.
void LightCoords(const Eigen::Matrix4f& light_view_proj, int n, const float* __restrict x,
                 const float* __restrict y, const float* __restrict z, float* __restrict nx,
                 float* __restrict ny, float* __restrict nz) {
  const Rows4 m(light_view_proj);
  for (int k = 0; k < n; ++k) {
    const float px = 0.5f * (x[k] + x[k + 1]), py = 0.5f * (y[k] + y[k + 1]);
    const float pz = 0.5f * (z[k] + z[k + 1]);
    float c[4];
    m.Apply(px, py, pz, c);
    const float inv_w = 0.5f / c[3];
    nx[k] = c[0] * inv_w + 0.5f, ny[k] = c[1] * inv_w + 0.5f, nz[k] = c[2] * inv_w + 0.5f;
  }
}

}  // namespace

void StrandLighting::Compute(const StrandShadeInputs& in, const Eigen::Vector3f& light_dir,
                             const StrandGeometry& g, int strand) {
  const int n = g.verts_per_strand;
  for (auto* v :
       {&p_[0], &p_[1], &p_[2], &d_[0], &d_[1], &d_[2], &nx_, &ny_, &nz_, &bx_, &by_, &bz_})
    v->resize(n);
  const size_t first = static_cast<size_t>(strand) * n;
  const float* p = &g.position[3 * first];
  for (int c = 0; c < 3; ++c) {
    float* d = d_[c].data();
    for (int k = 0; k < n; ++k) p_[c][k] = p[3 * k + c];
    d[0] = p[3 + c] - p[c];
    for (int k = 1; k + 1 < n; ++k) d[k] = p[3 * (k + 1) + c] - p[3 * (k - 1) + c];
    d[n - 1] = p[3 * (n - 1) + c] - p[3 * (n - 2) + c];
  }
  VertexRadiance::Inputs vin{
      p_[0].data(),
      p_[1].data(),
      p_[2].data(),
      &g.wetness[first],
      d_[0].data(),
      d_[1].data(),
      d_[2].data(),
      Eigen::Vector3f(g.color[3 * strand], g.color[3 * strand + 1], g.color[3 * strand + 2]),
      in.eye.cast<float>(),
      light_dir,
      in.light_color.cast<float>(),
      static_cast<float>(in.ambient)};
  radiance_.Compute(in.shading, vin, n);
  if (in.shadow.enabled) {
    LightCoords(in.shadow.light_view_proj, n - 1, p_[0].data(), p_[1].data(), p_[2].data(),
                nx_.data(), ny_.data(), nz_.data());
    LightCoords(in.shadow.body_light_view_proj, n - 1, p_[0].data(), p_[1].data(), p_[2].data(),
                bx_.data(), by_.data(), bz_.data());
  }
}

}  // namespace hairsim

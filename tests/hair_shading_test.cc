// Kajiya-Kay's two implementations (renderer/src/hair_shading.h): the GLSL
// Radiance() the compute shaders run and the C++ loops of the CPU strand
// path must give the same radiance for the same inputs. Label: gl.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hairsim/renderer/egl_context.h"
#include "renderer/src/gl_program.h"
#include "renderer/src/hair_shading.h"
#include "sim/src/rng.h"

namespace hairsim {
namespace {

// One shading input: a point, a unit tangent, wetness, light transmittance
// and an albedo.
struct Sample {
  Eigen::Vector3f p, t, albedo;
  float wet = 0, shadow = 1;
};

std::vector<Sample> RandomSamples(int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Sample> out(n);
  for (Sample& s : out) {
    s.p = Eigen::Vector3f(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.3, 0.1), rng.Uniform(-0.2, 0.2));
    Eigen::Vector3f t(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    s.t = t.norm() > 1e-3f ? t.normalized() : Eigen::Vector3f::UnitY();
    s.albedo = Eigen::Vector3f(rng.Uniform(0, 1), rng.Uniform(0, 1), rng.Uniform(0, 1));
    s.wet = static_cast<float>(rng.Uniform());
    s.shadow = static_cast<float>(rng.Uniform());
  }
  // Edge cases: dry and lit, wet and in full shadow.
  out[0].wet = 0, out[0].shadow = 1;
  out[1].wet = 1, out[1].shadow = 0;
  return out;
}

// The C++ path: VertexRadiance at each sample (each its own one-vertex
// strand, so its albedo can differ), under the sample's shadow.
std::vector<Eigen::Vector3f> CppRadiance(const HairShading& sh, const Light& light, const Vec3& eye,
                                         const std::vector<Sample>& samples) {
  std::vector<Eigen::Vector3f> out;
  VertexRadiance r;
  for (const Sample& s : samples) {
    VertexRadiance::Inputs in{&s.p.x(),
                              &s.p.y(),
                              &s.p.z(),
                              &s.wet,
                              &s.t.x(),
                              &s.t.y(),
                              &s.t.z(),
                              s.albedo,
                              eye.cast<float>(),
                              light.direction.normalized().cast<float>(),
                              light.color.cast<float>(),
                              static_cast<float>(light.ambient)};
    r.Compute(sh, in, 1);
    out.push_back(r.Shadowed(0, s.shadow));
  }
  return out;
}

// The GLSL path: kShadingGlsl's Radiance() in a compute shader, one
// invocation a sample.
constexpr const char* kRadianceMain = R"(
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { vec4 samples[]; };  // p, t, albedo, (wet, shadow)
layout(std430, binding = 1) writeonly buffer Out { vec4 radiance[]; };
uniform int u_count;
void main() {
  int i = int(gl_GlobalInvocationID.x);
  if (i >= u_count) return;
  vec4 p = samples[4 * i], t = samples[4 * i + 1], a = samples[4 * i + 2], ws = samples[4 * i + 3];
  radiance[i] = vec4(Radiance(a.rgb, p.xyz, normalize(t.xyz + vec3(1e-9)), ws.x, ws.y), 0.0);
}
)";

class HairShadingGLTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const Status s = EglContext::Create("auto", &ctx_);
    ASSERT_TRUE(s.ok()) << s.message();
    ASSERT_TRUE(ctx_->MakeCurrent().ok());
    ASSERT_TRUE(CompileProgram({{GL_COMPUTE_SHADER,
                                 Concat({"#version 450 core\n", kShadingGlsl, kRadianceMain})}},
                               &prog_)
                    .ok());
    glCreateBuffers(3, bufs_);
  }
  void TearDown() override {
    if (ctx_ == nullptr) return;
    glDeleteBuffers(3, bufs_);
    if (prog_) glDeleteProgram(prog_);
    ctx_->Release();
  }

  std::vector<Eigen::Vector3f> GlslRadiance(const HairShading& sh, const Light& light,
                                            const Vec3& eye, const std::vector<Sample>& samples) {
    std::vector<float> in;  // four vec4 a sample: p, t, albedo, (wet, shadow)
    for (const Sample& s : samples) {
      for (const Eigen::Vector3f& v : {s.p, s.t, s.albedo})
        in.insert(in.end(), {v.x(), v.y(), v.z(), 0.0f});
      in.insert(in.end(), {s.wet, s.shadow, 0.0f, 0.0f});
    }
    const int n = static_cast<int>(samples.size());
    Upload(bufs_[0], in.size() * 4, in.data());
    Upload(bufs_[1], static_cast<size_t>(n) * 16, nullptr);
    const ShadingBlock block = MakeShadingBlock(sh, light, eye);
    Upload(bufs_[2], sizeof block, &block);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, bufs_[0]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, bufs_[1]);
    glBindBufferBase(GL_UNIFORM_BUFFER, kShadingBinding, bufs_[2]);
    glUseProgram(prog_);
    SetInt(prog_, "u_count", n);
    glDispatchCompute(static_cast<GLuint>((n + 63) / 64), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<float> out(static_cast<size_t>(n) * 4);
    glGetNamedBufferSubData(bufs_[1], 0, static_cast<GLsizeiptr>(out.size() * 4), out.data());
    EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
    std::vector<Eigen::Vector3f> r;
    for (int i = 0; i < n; ++i) r.emplace_back(out[4 * i], out[4 * i + 1], out[4 * i + 2]);
    return r;
  }

  std::unique_ptr<EglContext> ctx_;
  GLuint prog_ = 0;
  GLuint bufs_[3] = {};
};

// Per input, every channel within 1e-4 relative (or 1e-5 absolute, for the
// darkest): float rounding and the drivers' pow differ, the formula may not.
TEST_F(HairShadingGLTest, GlslAndCppGiveTheSameRadiancePerInput) {
  const Vec3 eye(0.3, 0.1, 1.1);
  Light light;
  HairShading varied;  // every parameter away from its default
  varied.shininess_dry = 25, varied.shininess_wet = 90, varied.fa_dry = 0.5, varied.fa_wet = 0.9;
  varied.kd = 0.7, varied.ks_dry = 0.3, varied.ks_wet = 0.6, varied.wet_darkening = 0.3;
  Light other;
  other.direction = Vec3(-0.5, 0.6, 0.2), other.color = Vec3(0.8, 0.9, 1.0), other.ambient = 0.3;
  const std::vector<Sample> samples = RandomSamples(2000, 7);
  int compared = 0;
  for (const auto& [sh, li] : {std::pair{HairShading{}, light}, std::pair{varied, other}}) {
    const std::vector<Eigen::Vector3f> cpp = CppRadiance(sh, li, eye, samples);
    const std::vector<Eigen::Vector3f> glsl = GlslRadiance(sh, li, eye, samples);
    ASSERT_EQ(cpp.size(), glsl.size());
    for (size_t i = 0; i < cpp.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const float a = cpp[i][c], b = glsl[i][c];
        ASSERT_NEAR(a, b, std::max(1e-5f, 1e-4f * std::abs(a)))
            << "sample " << i << " channel " << c << " wet " << samples[i].wet << " shadow "
            << samples[i].shadow;
        ++compared;
      }
  }
  EXPECT_EQ(compared, 2 * 2000 * 3);
}

// The radiance must depend on what the formula says it does, in both: a
// check that the comparison above is not between two constants.
TEST_F(HairShadingGLTest, BothRespondToWetnessAndShadow) {
  const Vec3 eye(0, 0, 1.2);
  std::vector<Sample> s = RandomSamples(4, 3);
  s[1] = s[0], s[1].wet = 1.0f - s[0].wet;
  s[2] = s[0], s[2].shadow = 0.0f, s[0].shadow = 1.0f;
  for (const auto& r : {CppRadiance({}, {}, eye, s), GlslRadiance({}, {}, eye, s)}) {
    EXPECT_GT((r[0] - r[1]).norm(), 1e-3f);  // wetness changes colour
    EXPECT_GT(r[0].sum(), r[2].sum());       // shadow darkens
    EXPECT_GT(r[2].sum(), 0.0f);             // ambient survives full shadow
  }
}

}  // namespace
}  // namespace hairsim

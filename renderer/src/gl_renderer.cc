// The GL backend (see gl_renderer.h): Render is the list of passes, each a
// member of Impl; camera maths in camera_math.h, GL helpers in
// gl_program.h, hair shading in hair_shading.h.
#include "hairsim/renderer/gl_renderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "camera_math.h"
#include "gl_program.h"
#include "hair_shading.h"
#include "hairsim/sim/thread_pool.h"
#include "lock_if.h"
#include "shaders.h"
#include "srgb.h"
#include "strand_lighting.h"
#include "strand_raster.h"

namespace hairsim {
namespace {

using Clock = std::chrono::steady_clock;

// Depth over which hair weights fall by e in the blend, m.
constexpr double kLayer = 0.03;
// Frames up to 2560x1600 keep their buffers from one frame to the next.
constexpr size_t kKeepBuffersPixels = 2560 * 1600;

// Shader storage bindings of the strand passes.
enum Binding {
  kBufPositions,
  kBufWetness,
  kBufStrands,
  kBufOpacity,
  kBufAccum,
  kBufOut,
  kBufStrandsLight,  // kBufStrands for the opacity map (LightLevelOfDetail), bound in its place
  kBindings
};

// Milliseconds since the last call (or construction), and since construction.
class Lap {
 public:
  double operator()() {
    const Clock::time_point now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }
  double total() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  }

 private:
  Clock::time_point start_ = Clock::now(), last_ = start_;
};

// What the passes of one frame share: sizes, the views of the eye and of
// the key light, and the hair's reference depth.
struct FrameViews {
  const RenderScene* scene = nullptr;
  const StrandGeometry* g = nullptr;  // null: body only
  int w = 0, h = 0, ss = 0, slices = 0;
  int bs = 0;  // the body's depth map from the light, texels a side (BodyShadowSize)
  int strands = 0, vps = 0, segments = 0;
  size_t npix = 0;
  GLuint groups = 0;        // compute groups of 64 segments
  Vec3 ldir;                // towards the light, unit
  double light_radius = 0;  // of the sphere around the scene the light's view holds, m
  Mat4f light_view, light_vp, view, vp;
  Mat4f body_light_vp;           // the body's depth map's view: the body's bounds only
  double body_light_radius = 0;  // m
  double px_per_m_eye = 0;       // pixels per metre at unit view depth
  double zref = 0;               // view depth of the nearest hair in front of the eye, m
  int strand_stride = 1;         // level of detail drawn
  bool body_cached = false;      // the body's targets hold this frame's body (BodyCache)
};

// The body's shadow is hard-edged (a depth test), the hair's soft (summed
// opacity): the body's depth map from the light is twice as fine as the
// opacity map.
int BodyShadowSize(const RenderScene& scene) {
  return std::min(4096, 2 * scene.shadow_size);
}

FrameViews FrameViewsOf(const RenderScene& scene) {
  FrameViews f;
  f.scene = &scene;
  f.g = scene.strands;
  f.w = scene.width, f.h = scene.height;
  f.ss = scene.shadow_size, f.slices = scene.shadow_slices;
  f.bs = BodyShadowSize(scene);
  f.strands = f.g ? f.g->strand_count : 0;
  f.vps = f.g ? f.g->verts_per_strand : 0;
  f.segments = f.strands * std::max(0, f.vps - 1);
  f.npix = static_cast<size_t>(f.w) * f.h;
  f.groups = static_cast<GLuint>((f.segments + 63) / 64);
  return f;
}

// Centre and radius (m) of a sphere around the body and the strands
// (every seventh strand vertex, of strands of a radius), the strands in
// chunks on `pool` (min and max: the same box for any chunking).
std::pair<Vec3, double> SceneBounds(const BodyMesh& body, const StrandGeometry* g,
                                    ThreadPool* pool) {
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  for (size_t i = 0; i + 2 < body.position.size(); i += 3) {
    const Vec3 p(body.position[i], body.position[i + 1], body.position[i + 2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (g != nullptr) {
    const int chunks = pool ? pool->threads() : 1;
    std::vector<Eigen::Vector3f> clo(chunks, Eigen::Vector3f::Constant(1e30f));
    std::vector<Eigen::Vector3f> chi(chunks, Eigen::Vector3f::Constant(-1e30f));
    ParallelFor(pool, g->strand_count, [&](int s0, int s1, int chunk) {
      Eigen::Vector3f l = clo[chunk], h = chi[chunk];
      for (int s = s0; s < s1; ++s) {
        if (!(g->radius[s] > 0.0f)) continue;  // not built (WispStrides)
        const size_t first = static_cast<size_t>(s) * g->verts_per_strand;
        for (int v = 0; v < g->verts_per_strand; v += 7) {
          const Eigen::Vector3f p(&g->position[3 * (first + v)]);
          if (!p.allFinite()) continue;
          l = l.cwiseMin(p);
          h = h.cwiseMax(p);
        }
      }
      clo[chunk] = l, chi[chunk] = h;
    });
    for (int c = 0; c < chunks; ++c) {
      lo = lo.cwiseMin(clo[c].cast<double>());
      hi = hi.cwiseMax(chi[c].cast<double>());
    }
  }
  if (!(lo.array() <= hi.array()).all()) lo = hi = Vec3::Zero();
  return {0.5 * (lo + hi), std::max(0.05, 0.5 * (hi - lo).norm() * 1.05)};
}

// What the body's targets hold: its depth map from the light, and its
// ambient light, direct light and depth from the camera. They depend on
// the camera, the frame's size, the light, the body and the shadow
// setting, not on the hair (whose shadow on the skin the composite adds),
// so a frame that changes none of them draws no body: a salon preview's
// still camera while the hair moves.
struct BodyCache {
  bool valid = false;
  Camera camera;
  Light light;
  BodyMesh body;
  int width = 0, height = 0, shadow_size = 0;
  bool shadows = false;

  bool Holds(const RenderScene& s) const {
    const Camera& c = s.camera;
    return valid && c.eye == camera.eye && c.target == camera.target && c.up == camera.up &&
           c.fov_y == camera.fov_y && c.near_plane == camera.near_plane &&
           c.far_plane == camera.far_plane && s.light.direction == light.direction &&
           s.light.color == light.color && s.light.ambient == light.ambient &&
           s.body.color == body.color && s.body.position == body.position &&
           s.body.normal == body.normal && s.body.index == body.index && s.width == width &&
           s.height == height && s.shadow_size == shadow_size && s.shadows == shadows;
  }
  void Remember(const RenderScene& s) {
    camera = s.camera, light = s.light, body = s.body;
    width = s.width, height = s.height, shadow_size = s.shadow_size, shadows = s.shadows;
    valid = true;
  }
};

// The orthographic view of a light shining along -ldir (unit) onto the
// sphere (centre, radius, m): *view, and view and projection together.
Mat4f LightViewProj(const Vec3& centre, double radius, const Vec3& ldir, Mat4f* view) {
  const Vec3 up = std::abs(ldir.y()) > 0.95 ? Vec3::UnitZ() : Vec3::UnitY();
  *view = LookAt(centre + ldir * (2.0 * radius), centre, up);
  return Ortho(radius, radius, 3.0 * radius) * *view;
}

GLenum DrainGlErrors() {
  GLenum first = GL_NO_ERROR;
  for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError())
    if (first == GL_NO_ERROR) first = e;
  return first;
}

}  // namespace

struct GlRenderer::Impl {
  GLuint opacity_prog = 0, prefix_prog = 0, shade_prog = 0, composite_prog = 0;
  GLuint body_depth_prog = 0, body_prog = 0;
  GLuint vao = 0;
  GLuint buf[kBindings] = {};  // shader storage, by Binding
  GLuint shading_ubo = 0;      // ShadingBlock at kShadingBinding
  GLuint body_vbo = 0, body_nbo = 0, body_ibo = 0;
  // Light depth map (body), camera MSAA target and its resolve.
  GLuint light_fbo = 0, light_depth = 0;
  // Colour attachments: 0 the body's ambient light, 1 its direct light.
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_direct = 0, msaa_depth = 0;
  GLuint resolve_fbo = 0, resolve_color = 0, resolve_direct = 0, resolve_depth = 0;
  BodyCache body_cache;               // what the body targets hold
  std::mutex* driver_lock = nullptr;  // held for GL calls (GlRendererOptions::software_driver_lock)
  int shadow_size = 0, width = 0, height = 0;
  // The C++ strand passes (StrandPath::kCpu) and what they read back.
  std::unique_ptr<StrandRaster> cpu;
  std::vector<uint32_t> cpu_opacity;
  std::vector<float> cpu_light_depth, cpu_body_depth, cpu_body_color, cpu_body_direct;
  std::vector<float> cpu_hair_depth;   // cpu_body_depth, 1 where the body covers part of a pixel
  std::vector<uint8_t> cpu_body_runs;  // BodyRuns of cpu_body_color and cpu_body_direct
  std::vector<float> width_px, draw_radius, light_radius;  // per strand, level of detail

  ~Impl() {
    GLuint progs[] = {opacity_prog,   prefix_prog,     shade_prog,
                      composite_prog, body_depth_prog, body_prog};
    for (GLuint p : progs)
      if (p) glDeleteProgram(p);
    glDeleteBuffers(kBindings, buf);
    GLuint bufs[] = {body_vbo, body_nbo, body_ibo, shading_ubo};
    glDeleteBuffers(4, bufs);
    glDeleteVertexArrays(1, &vao);
    FreeTargets();
  }
  void FreeTargets() {
    GLuint fbos[] = {light_fbo, msaa_fbo, resolve_fbo};
    glDeleteFramebuffers(3, fbos);
    GLuint rbs[] = {msaa_color, msaa_direct, msaa_depth};
    glDeleteRenderbuffers(3, rbs);
    GLuint tex[] = {light_depth, resolve_color, resolve_direct, resolve_depth};
    glDeleteTextures(4, tex);
    light_fbo = msaa_fbo = resolve_fbo = msaa_color = msaa_direct = msaa_depth = 0;
    light_depth = resolve_color = resolve_direct = resolve_depth = 0;
    shadow_size = width = height = 0;
    body_cache.valid = false;
  }

  static GLuint Texture(GLenum format, int w, int h) {
    GLuint t;
    glCreateTextures(GL_TEXTURE_2D, 1, &t);
    glTextureStorage2D(t, 1, format, w, h);
    glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return t;
  }

  Status EnsureTargets(int w, int h, int s) {
    if (w == width && h == height && s == shadow_size) return Status::Ok();
    FreeTargets();
    light_depth = Texture(GL_DEPTH_COMPONENT32F, s, s);
    glCreateFramebuffers(1, &light_fbo);
    glNamedFramebufferTexture(light_fbo, GL_DEPTH_ATTACHMENT, light_depth, 0);
    glCreateRenderbuffers(1, &msaa_color);
    glNamedRenderbufferStorageMultisample(msaa_color, 4, GL_RGBA16F, w, h);
    glCreateRenderbuffers(1, &msaa_direct);
    glNamedRenderbufferStorageMultisample(msaa_direct, 4, GL_RGBA16F, w, h);
    glCreateRenderbuffers(1, &msaa_depth);
    glNamedRenderbufferStorageMultisample(msaa_depth, 4, GL_DEPTH_COMPONENT32F, w, h);
    glCreateFramebuffers(1, &msaa_fbo);
    glNamedFramebufferRenderbuffer(msaa_fbo, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color);
    glNamedFramebufferRenderbuffer(msaa_fbo, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, msaa_direct);
    glNamedFramebufferRenderbuffer(msaa_fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
    resolve_color = Texture(GL_RGBA16F, w, h);
    resolve_direct = Texture(GL_RGBA16F, w, h);
    resolve_depth = Texture(GL_DEPTH_COMPONENT32F, w, h);
    glCreateFramebuffers(1, &resolve_fbo);
    glNamedFramebufferTexture(resolve_fbo, GL_COLOR_ATTACHMENT0, resolve_color, 0);
    glNamedFramebufferTexture(resolve_fbo, GL_COLOR_ATTACHMENT1, resolve_direct, 0);
    const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(msaa_fbo, 2, both);
    glNamedFramebufferDrawBuffers(resolve_fbo, 2, both);
    glNamedFramebufferTexture(resolve_fbo, GL_DEPTH_ATTACHMENT, resolve_depth, 0);
    for (GLuint f : {light_fbo, msaa_fbo, resolve_fbo})
      if (glCheckNamedFramebufferStatus(f, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        FreeTargets();
        return {StatusCode::kInternal, "renderer: framebuffer incomplete"};
      }
    width = w;
    height = h;
    shadow_size = s;
    return Status::Ok();
  }

  // Whether the frame's hair passes and composite (2-4) run in C++: no GL
  // call, so Render lets the driver's lock go for them.
  bool CppHair(const FrameViews& f) const { return cpu && f.segments > 0; }

  // The passes of Render, in order.
  void SetupViews(FrameViews* f);
  void Upload(const FrameViews& f);
  void BodyPass(const FrameViews& f);
  void DrawBodyFromLight(const FrameViews& f);
  void DrawBody(const FrameViews& f);
  void ReadBackBody(const FrameViews& f);
  void HairShadowPass(const FrameViews& f);
  void HairPass(const FrameViews& f);
  void Composite(const FrameViews& f, Image* out, RenderTimings* t);
  void ReleaseFrameBuffers();

  // The parts of the passes.
  void StrandLevelOfDetailAndDepth(FrameViews* f);
  void StrandUniforms(GLuint p, const FrameViews& f, bool light);
  void ShadowUniforms(GLuint p, const FrameViews& f);
  void CpuShade(const FrameViews& f);
  StrandView CpuView(const FrameViews& f, bool light) const;
  StrandShadow CpuShadow(const FrameViews& f) const;
};

namespace {

// Whether the current context draws on Mesa's software rasterizers
// (llvmpipe, softpipe).
bool SoftwareRasterizer() {
  const char* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const std::string renderer = name != nullptr ? name : "";
  return renderer.find("llvmpipe") != std::string::npos ||
         renderer.find("softpipe") != std::string::npos;
}

// kAuto: the C++ strand passes on a software rasterizer, the compute
// shaders elsewhere. Needs a current context.
StrandPath ResolveStrandPath(StrandPath requested) {
  if (requested != StrandPath::kAuto) return requested;
  return SoftwareRasterizer() ? StrandPath::kCpu : StrandPath::kCompute;
}

}  // namespace

Status GlRenderer::Create(std::unique_ptr<GlRenderer>* out, const GlRendererOptions& options) {
  std::unique_ptr<GlRenderer> r(new GlRenderer());
  r->impl_ = std::make_unique<Impl>();
  Impl& m = *r->impl_;
  using namespace shaders;
  struct P {
    GLuint* prog;
    std::vector<std::pair<GLenum, std::string>> stages;
  };
  const P programs[] = {
      {&m.opacity_prog,
       {{GL_COMPUTE_SHADER,
         Concat({kVersion, kStrandCommon, kShadingGlsl, kOpacity, kStrandMain})}}},
      {&m.prefix_prog, {{GL_COMPUTE_SHADER, Concat({kVersion, kOpacityPrefix})}}},
      {&m.shade_prog,
       {{GL_COMPUTE_SHADER,
         Concat({kVersion, kStrandCommon, kShadingGlsl, kShadowLookup, kHairShade, kStrandMain})}}},
      {&m.composite_prog,
       {{GL_COMPUTE_SHADER, Concat({kVersion, kSrgbGlsl, kShadowLookup, kComposite})}}},
      {&m.body_depth_prog,
       {{GL_VERTEX_SHADER, Concat({kVersion, kBodyVertex})},
        {GL_FRAGMENT_SHADER, Concat({kVersion, kBodyDepthFragment})}}},
      {&m.body_prog,
       {{GL_VERTEX_SHADER, Concat({kVersion, kBodyVertex})},
        {GL_FRAGMENT_SHADER, Concat({kVersion, kShadowLookup, kBodyFragment})}}},
  };
  for (const P& p : programs)
    if (Status s = CompileProgram(p.stages, p.prog); !s.ok()) return s;
  glCreateBuffers(kBindings, m.buf);
  glCreateBuffers(1, &m.shading_ubo);
  glCreateBuffers(1, &m.body_vbo);
  glCreateBuffers(1, &m.body_nbo);
  glCreateBuffers(1, &m.body_ibo);
  glCreateVertexArrays(1, &m.vao);
  if (SoftwareRasterizer()) m.driver_lock = options.software_driver_lock;
  const StrandPath path = ResolveStrandPath(options.strands);
  if (path == StrandPath::kCpu) {
    const int threads = options.cpu_threads > 0
                            ? options.cpu_threads
                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    m.cpu = std::make_unique<StrandRaster>(threads);
  }
  *out = std::move(r);
  return Status::Ok();
}

GlRenderer::~GlRenderer() = default;

bool GlRenderer::KeepsBodyOf(const RenderScene& scene) const {
  return impl_->body_cache.Holds(scene);
}

StrandPath GlRenderer::strand_path() const {
  return impl_->cpu ? StrandPath::kCpu : StrandPath::kCompute;
}

std::mutex* GlRenderer::driver_lock() const {
  return impl_->driver_lock;
}

Status GlRenderer::Render(const RenderScene& scene, Image* out, RenderTimings* timings) {
  if (Status s = ValidateScene(scene); !s.ok()) return s;
  Impl& m = *impl_;
  RenderTimings t;
  Lap lap;
  FrameViews f = FrameViewsOf(scene);
  f.body_cached = m.body_cache.Holds(scene);
  m.SetupViews(&f);
  const double views_ms = lap();
  // GL calls from here, under the driver's lock where there is one; the
  // C++ strand passes make none and run without it.
  std::unique_lock<std::mutex> gl = LockIf(m.driver_lock);
  if (Status s = m.EnsureTargets(scene.width, scene.height, BodyShadowSize(scene)); !s.ok())
    return s;
  DrainGlErrors();
  m.Upload(f);
  t.upload_ms = lap();  // with any wait for the lock
  m.BodyPass(f);
  m.body_cache.Remember(scene);
  t.body_ms = lap();
  const bool let_go = m.CppHair(f) && gl.mutex() != nullptr;
  if (let_go) gl.unlock();
  m.HairShadowPass(f);
  t.shadow_ms = views_ms + lap();  // with the views and the level of detail
  m.HairPass(f);
  t.hair_ms = lap();
  m.Composite(f, out, &t);
  if (let_go) gl.lock();
  if (f.npix > kKeepBuffersPixels) m.ReleaseFrameBuffers();
  t.strand_stride = f.strand_stride;
  t.body_drawn = !f.body_cached;
  const GLenum err = DrainGlErrors();
  t.total_ms = lap.total();
  if (timings != nullptr) *timings = t;
  if (err != GL_NO_ERROR) {
    char b[64];
    std::snprintf(b, sizeof b, "renderer: OpenGL error 0x%x", err);
    return {StatusCode::kInternal, b};
  }
  return Status::Ok();
}

// Strand arrays (the compute path's; the C++ passes read them directly):
// positions, wetness, and per strand its colour and drawn radius in each
// view (the level of detail's); the shading block, the body mesh.
void GlRenderer::Impl::Upload(const FrameViews& f) {
  const StrandGeometry* g = f.g;
  for (int k = 0; k < kBindings; ++k) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, k, buf[k]);
  if (g != nullptr && f.segments > 0 && !cpu) {
    hairsim::Upload(buf[kBufPositions], g->position.size() * 4, g->position.data());
    hairsim::Upload(buf[kBufWetness], g->wetness.size() * 4, g->wetness.data());
    std::vector<float> per_strand(static_cast<size_t>(f.strands) * 4);
    for (const auto& [target, radius] :
         {std::pair{kBufStrands, &draw_radius}, std::pair{kBufStrandsLight, &light_radius}}) {
      for (int s = 0; s < f.strands; ++s) {
        for (int k = 0; k < 3; ++k) per_strand[s * 4 + k] = g->color[s * 3 + k];
        per_strand[s * 4 + 3] = (*radius)[s];
      }
      hairsim::Upload(buf[target], per_strand.size() * 4, per_strand.data());
    }
    const ShadingBlock block =
        MakeShadingBlock(f.scene->shading, f.scene->light, f.scene->camera.eye);
    hairsim::Upload(shading_ubo, sizeof block, &block);
    glBindBufferBase(GL_UNIFORM_BUFFER, kShadingBinding, shading_ubo);
  }
  if (f.body_cached) return;
  const BodyMesh& body = f.scene->body;
  hairsim::Upload(body_vbo, body.position.size() * 4, body.position.data());
  hairsim::Upload(body_nbo, body.normal.size() * 4, body.normal.data());
  hairsim::Upload(body_ibo, body.index.size() * 4, body.index.data());
  glVertexArrayVertexBuffer(vao, 0, body_vbo, 0, 12);
  glVertexArrayVertexBuffer(vao, 1, body_nbo, 0, 12);
  for (GLuint a : {0u, 1u}) {
    glEnableVertexArrayAttrib(vao, a);
    glVertexArrayAttribFormat(vao, a, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao, a, a);
  }
  glVertexArrayElementBuffer(vao, body_ibo);
}

// The eye's view, an orthographic key light around the scene, and the
// strands' level of detail and reference depth.
void GlRenderer::Impl::SetupViews(FrameViews* f) {
  const RenderScene& scene = *f->scene;
  f->ldir = scene.light.direction.normalized();
  // The opacity map holds the hair and the body; the body's depth map the
  // body alone, so it does not move with the hair (a still body is drawn
  // once: BodyCache).
  const auto [centre, radius] = SceneBounds(scene.body, f->g, cpu ? cpu->pool() : nullptr);
  f->light_radius = radius;
  f->light_vp = LightViewProj(centre, radius, f->ldir, &f->light_view);
  const auto [body_centre, body_radius] = SceneBounds(scene.body, nullptr, nullptr);
  f->body_light_radius = body_radius;
  Mat4f body_view;
  f->body_light_vp = LightViewProj(body_centre, body_radius, f->ldir, &body_view);
  const Camera& cam = scene.camera;
  f->view = LookAt(cam.eye, cam.target, cam.up);
  f->vp = Perspective(cam.fov_y, static_cast<double>(f->w) / f->h, cam.near_plane, cam.far_plane) *
          f->view;
  f->px_per_m_eye = 0.5 * f->h / std::tan(0.5 * cam.fov_y);
  f->zref = cam.near_plane;
  if (f->segments > 0) StrandLevelOfDetailAndDepth(f);
}

// Reference depth: the nearest hair vertex in front of the camera (the
// depth weights start there). The strand level of detail
// (RenderScene::max_strand_stride) from each strand's widest drawn width,
// at its nearest vertex.
void GlRenderer::Impl::StrandLevelOfDetailAndDepth(FrameViews* f) {
  const StrandGeometry& g = *f->g;
  const Camera& cam = f->scene->camera;
  const Eigen::Vector3f fwd = (cam.target - cam.eye).normalized().cast<float>();
  const Eigen::Vector3f eye = cam.eye.cast<float>();
  const float near_plane = static_cast<float>(cam.near_plane);
  const int vps = f->vps;
  width_px.resize(f->strands);
  ThreadPool* pool = cpu ? cpu->pool() : nullptr;                 // the C++ passes' threads
  std::vector<float> nearest(pool ? pool->threads() : 1, 1e30f);  // per chunk
  ParallelFor(pool, f->strands, [&](int s0, int s1, int chunk) {
    for (int s = s0; s < s1; ++s) {
      if (!(g.radius[s] > 0.0f)) {  // not built, or an empty slot: not drawn
        width_px[s] = 0.0f;
        continue;
      }
      float z_min = 1e30f;
      for (int v = 0; v < vps; ++v) {
        const float* p = &g.position[3 * (static_cast<size_t>(s) * vps + v)];
        z_min = std::min(z_min, (Eigen::Vector3f(p[0], p[1], p[2]) - eye).dot(fwd));
      }
      if (z_min > near_plane) nearest[chunk] = std::min(nearest[chunk], z_min);
      width_px[s] = StrandWidthPx(*f->scene, g.radius[s], std::max(z_min, near_plane));
    }
  });
  const float z_near = *std::min_element(nearest.begin(), nearest.end());
  if (z_near < 1e29f) f->zref = z_near;
  f->strand_stride =
      StrandLevelOfDetail(g.radius, width_px, g.strands_per_wisp, g.children_per_wisp,
                          f->scene->max_strand_stride, &draw_radius);
  LightLevelOfDetail(draw_radius, g.strands_per_wisp, &light_radius);
}

// The strand walk's view uniforms: the light's (orthographic, the shadow
// map's size) or the eye's.
void GlRenderer::Impl::StrandUniforms(GLuint p, const FrameViews& f, bool light) {
  SetInt(p, "u_verts_per_strand", f.vps);
  SetInt(p, "u_segment_count", f.segments);
  SetMat(p, "u_view_proj", light ? f.light_vp : f.vp);
  SetMat(p, "u_view", light ? f.light_view : f.view);
  SetVec2(p, "u_viewport", light ? f.ss : f.w, light ? f.ss : f.h);
  SetFloat(p, "u_px_per_m", light ? f.ss / (2.0 * f.light_radius) : f.px_per_m_eye);
  SetInt(p, "u_ortho", light ? 1 : 0);
  SetFloat(p, "u_width_scale", f.scene->shading.width_scale);
  SetFloat(p, "u_taper", f.scene->shading.taper);
  SetFloat(p, "u_tip_width", f.scene->shading.tip_width);
}

void GlRenderer::Impl::ShadowUniforms(GLuint p, const FrameViews& f) {
  SetMat(p, "u_light_view_proj", f.light_vp);
  SetMat(p, "u_body_light_view_proj", f.body_light_vp);
  SetInt(p, "u_shadow_size", f.ss);
  SetInt(p, "u_slices", f.slices);
  SetInt(p, "u_shadows", f.scene->shadows ? 1 : 0);
  SetFloat(p, "u_kappa", 1.0);
}

// The C++ passes' view: the light's or the eye's, as StrandUniforms.
StrandView GlRenderer::Impl::CpuView(const FrameViews& f, bool light) const {
  return StrandView{light ? f.light_vp : f.vp,
                    light ? f.light_view : f.view,
                    light ? f.ss : f.w,
                    light ? f.ss : f.h,
                    static_cast<float>(light ? f.ss / (2.0 * f.light_radius) : f.px_per_m_eye),
                    light,
                    static_cast<float>(f.scene->shading.width_scale),
                    light ? light_radius.data() : draw_radius.data(),
                    static_cast<float>(f.scene->shading.taper),
                    static_cast<float>(f.scene->shading.tip_width)};
}

// Pass 1: the body, its depth from the light and then its light from the
// camera; nothing when the targets hold this frame's body already
// (BodyCache). The C++ passes keep a copy of what the targets hold.
void GlRenderer::Impl::BodyPass(const FrameViews& f) {
  glBindTextureUnit(1, light_depth);  // read by the body's and the composite's shaders
  if (!f.body_cached) {
    DrawBodyFromLight(f);
    DrawBody(f);
  }
  glBindTextureUnit(0, resolve_depth);
  glBindTextureUnit(2, resolve_color);
  glBindTextureUnit(3, resolve_direct);
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
}

void GlRenderer::Impl::DrawBodyFromLight(const FrameViews& f) {
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glBindFramebuffer(GL_FRAMEBUFFER, light_fbo);
  glViewport(0, 0, f.bs, f.bs);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  if (f.scene->shadows && !f.scene->body.index.empty()) {
    glUseProgram(body_depth_prog);
    SetMat(body_depth_prog, "u_mvp", f.body_light_vp);
    glBindVertexArray(vao);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(f.scene->body.index.size()), GL_UNSIGNED_INT,
                   nullptr);
  }
  if (cpu) {  // the C++ passes' copy, kept with the target
    cpu_light_depth.resize(static_cast<size_t>(f.bs) * f.bs);
    glGetTextureImage(light_depth, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
                      static_cast<GLsizei>(cpu_light_depth.size() * 4), cpu_light_depth.data());
  }
}

// The body from the camera, 4x MSAA, resolved: its ambient and direct
// light (kBodyFragment) and depth. Cleared, drawn and resolved only within
// the body's rectangle on screen (on llvmpipe the MSAA clear and resolve
// cost by the pixel); the rest of the resolved view is cleared plainly.
void GlRenderer::Impl::DrawBody(const FrameViews& f) {
  const RenderScene& scene = *f.scene;
  const BodyMesh& body = scene.body;
  const float clear[4] = {0, 0, 0, 0}, far_depth = 1.0f;
  glClearTexImage(resolve_color, 0, GL_RGBA, GL_FLOAT, clear);
  glClearTexImage(resolve_direct, 0, GL_RGBA, GL_FLOAT, clear);
  glClearTexImage(resolve_depth, 0, GL_DEPTH_COMPONENT, GL_FLOAT, &far_depth);
  const auto [bx, by, bw, bh] = ScreenBounds(body.position, f.vp, f.w, f.h);
  glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
  glViewport(0, 0, f.w, f.h);
  glEnable(GL_SCISSOR_TEST);
  glScissor(bx, by, bw, bh);
  glClearBufferfv(GL_COLOR, 0, clear);
  glClearBufferfv(GL_COLOR, 1, clear);
  glClear(GL_DEPTH_BUFFER_BIT);
  if (!body.index.empty()) {
    glUseProgram(body_prog);
    SetMat(body_prog, "u_mvp", f.vp);
    SetVec3(body_prog, "u_color", body.color);
    SetVec3(body_prog, "u_light_dir", f.ldir);
    SetVec3(body_prog, "u_light_color", scene.light.color);
    SetFloat(body_prog, "u_ambient", scene.light.ambient);
    ShadowUniforms(body_prog, f);
    SetFloat(body_prog, "u_normal_offset", std::max(0.002, 1.5 * 2.0 * f.body_light_radius / f.bs));
    glBindVertexArray(vao);
    // The body's meshes are closed and wind clockwise seen from outside:
    // their far sides are culled, not shaded and then hidden. The light's
    // depth pass keeps both sides.
    glEnable(GL_CULL_FACE);
    glFrontFace(GL_CW);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(body.index.size()), GL_UNSIGNED_INT, nullptr);
    glFrontFace(GL_CCW);
    glDisable(GL_CULL_FACE);
  }
  glDisable(GL_SCISSOR_TEST);
  if (bw > 0 && bh > 0) {
    for (GLenum a : {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1}) {
      glNamedFramebufferReadBuffer(msaa_fbo, a);
      glNamedFramebufferDrawBuffer(resolve_fbo, a);
      glBlitNamedFramebuffer(msaa_fbo, resolve_fbo, bx, by, bx + bw, by + bh, bx, by, bx + bw,
                             by + bh, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBlitNamedFramebuffer(msaa_fbo, resolve_fbo, bx, by, bx + bw, by + bh, bx, by, bx + bw,
                           by + bh, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(resolve_fbo, 2, both);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (cpu) ReadBackBody(f);
}

// The C++ passes' copy of the body's targets: ambient and direct light,
// depth, and the depth hair must be in front of (as kHairShade: the body
// hides hair only where it covers the whole pixel, see there).
void GlRenderer::Impl::ReadBackBody(const FrameViews& f) {
  glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
  cpu_body_depth.resize(f.npix);
  glGetTextureImage(resolve_depth, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
                    static_cast<GLsizei>(f.npix * 4), cpu_body_depth.data());
  for (auto [tex, copy] :
       {std::pair{resolve_color, &cpu_body_color}, std::pair{resolve_direct, &cpu_body_direct}}) {
    copy->resize(f.npix * 4);
    glGetTextureImage(tex, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(copy->size() * 4),
                      copy->data());
  }
  cpu_body_runs = BodyRuns(cpu_body_color.data(), cpu_body_direct.data(), f.npix);
  cpu_hair_depth = cpu_body_depth;
  for (size_t p = 0; p < f.npix; ++p)
    if (cpu_body_color[4 * p + 3] < 1.0f) cpu_hair_depth[p] = 1.0f;
}

// Pass 2: the hair's opacity map from the light (the C++ passes keep
// theirs on this side: the body's shaders do not read it).
void GlRenderer::Impl::HairShadowPass(const FrameViews& f) {
  const RenderScene& scene = *f.scene;
  if (CppHair(f)) {
    if (scene.shadows) cpu->Opacity(*f.g, CpuView(f, true), scene.shading, f.slices, &cpu_opacity);
    return;
  }
  ClearUint(buf[kBufOpacity], static_cast<size_t>(f.ss) * f.ss * f.slices, 0u);
  if (!scene.shadows || f.segments == 0) return;
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kBufStrands, buf[kBufStrandsLight]);
  glUseProgram(opacity_prog);
  StrandUniforms(opacity_prog, f, true);
  SetInt(opacity_prog, "u_shadow_size", f.ss);
  SetInt(opacity_prog, "u_slices", f.slices);
  glDispatchCompute(f.groups, 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kBufStrands, buf[kBufStrands]);
  glUseProgram(prefix_prog);
  SetInt(prefix_prog, "u_texels", f.ss * f.ss);
  SetInt(prefix_prog, "u_slices", f.slices);
  glDispatchCompute(static_cast<GLuint>((f.ss * f.ss + 63) / 64), 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

// Pass 3: every strand fragment shaded and summed per pixel.
void GlRenderer::Impl::HairPass(const FrameViews& f) {
  if (CppHair(f)) {
    CpuShade(f);  // composited in C++
    return;
  }
  ClearUint(buf[kBufAccum], f.npix * 5, 0u);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kBufAccum, buf[kBufAccum]);
  if (f.segments == 0) return;
  glUseProgram(shade_prog);
  StrandUniforms(shade_prog, f, false);
  ShadowUniforms(shade_prog, f);
  SetFloat(shade_prog, "u_layer", kLayer);
  SetFloat(shade_prog, "u_zref", f.zref);
  glDispatchCompute(f.groups, 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

// The C++ hair pass, from the body's depth and colour read back.
void GlRenderer::Impl::CpuShade(const FrameViews& f) {
  const RenderScene& scene = *f.scene;
  StrandShadeInputs in;
  in.body_depth = cpu_hair_depth.data();
  in.eye = scene.camera.eye;
  in.light_dir = f.ldir;
  in.light_color = scene.light.color;
  in.ambient = scene.light.ambient;
  in.shading = scene.shading;
  in.layer = kLayer;
  in.zref = f.zref;
  in.shadow = CpuShadow(f);
  cpu->Shade(*f.g, CpuView(f, false), in);
}

StrandShadow GlRenderer::Impl::CpuShadow(const FrameViews& f) const {
  return {f.scene->shadows, f.light_vp,         f.body_light_vp,        f.ss,
          f.slices,         cpu_opacity.data(), cpu_light_depth.data(), f.bs};
}

// Pass 4: hair over the body and the background, sRGB, read back.
void GlRenderer::Impl::Composite(const FrameViews& f, Image* out, RenderTimings* t) {
  out->width = f.w;
  out->height = f.h;
  out->rgba.resize(f.npix * 4);
  Lap lap;
  if (CppHair(f)) {  // the C++ sums (and the body's colour) are on this side
    t->readback_ms = 0.0;
    BodyLight body;
    body.ambient = cpu_body_color.data();
    body.direct = cpu_body_direct.data();
    body.runs = cpu_body_runs.data();
    body.depth = cpu_body_depth.data();
    body.inv_view_proj = f.vp.inverse();
    body.light_dir = f.ldir.cast<float>();
    body.width = f.w, body.height = f.h;
    body.shadow = CpuShadow(f);
    cpu->Composite(body, f.scene->background, f.scene->transparent, out->rgba.data());
    t->composite_ms = lap();
    return;
  }
  ClearUint(buf[kBufOut], f.npix, 0u);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kBufOut, buf[kBufOut]);
  glUseProgram(composite_prog);
  glProgramUniform2i(composite_prog, glGetUniformLocation(composite_prog, "u_size"), f.w, f.h);
  SetVec3(composite_prog, "u_background", f.scene->background);
  glProgramUniform1i(composite_prog, glGetUniformLocation(composite_prog, "u_transparent"),
                     f.scene->transparent ? 1 : 0);
  SetMat(composite_prog, "u_inv_view_proj", f.vp.inverse());
  SetVec3(composite_prog, "u_light_dir", f.ldir);
  ShadowUniforms(composite_prog, f);
  glDispatchCompute(static_cast<GLuint>((f.w + 7) / 8), static_cast<GLuint>((f.h + 7) / 8), 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  t->composite_ms = lap();
  glGetNamedBufferSubData(buf[kBufOut], 0, static_cast<GLsizeiptr>(f.npix * 4), out->rgba.data());
  t->readback_ms = lap();
}

// A frame over kKeepBuffersPixels gives its frame-sized buffers back (a
// 4096x4096 frame's ~1 GB would otherwise stay with the context for every
// smaller frame after it); smaller frames keep theirs, since fresh pages
// cost more here than filling them.
void GlRenderer::Impl::ReleaseFrameBuffers() {
  if (cpu) cpu->ReleaseScratch();
  std::vector<float>().swap(cpu_body_depth);
  std::vector<float>().swap(cpu_body_color);
  std::vector<float>().swap(cpu_body_direct);
  std::vector<uint8_t>().swap(cpu_body_runs);
  std::vector<float>().swap(cpu_hair_depth);
  for (int k : {kBufAccum, kBufOut}) glNamedBufferData(buf[k], 16, nullptr, GL_DYNAMIC_DRAW);
  FreeTargets();
}

}  // namespace hairsim

// hairsim_figure5: the paper's figure-5 scene run in-process on the
// simulation core and renderer (dry, wet, fixative side by side), until
// hairctl drives it through the service. Prints per-variant timings and
// shape measures, writes each variant's image and node states, and the three
// images side by side.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "hairsim/renderer/encode.h"
#include "hairsim/renderer/render_pool.h"
#include "hairsim/renderer/scene_builder.h"
#include "hairsim/sim/geometry.h"
#include "hairsim/sim/scenes.h"
#include "hairsim/sim/thread_pool.h"

using namespace hairsim;

int main(int argc, char** argv) {
  std::string out = "out/figure5";
  int frames = 90;
  int threads = 2;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      out = argv[++i];
    else if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: hairsim_figure5 [--out DIR] [--frames N] [--threads T]\n");
      return 2;
    }
  }
  if (frames < 1 || threads < 1) {
    std::fprintf(stderr, "hairsim_figure5: --frames and --threads must be at least 1\n");
    return 2;
  }
  std::filesystem::create_directories(out);
  std::unique_ptr<RenderPool> pool;
  if (Status st = RenderPool::Create(1, "auto", &pool); !st.ok()) {
    std::fprintf(stderr, "hairsim_figure5: %s\n", st.message().c_str());
    return 1;
  }
  std::printf("renderer: %s\n", pool->description().c_str());
  const int width = 640, height = 480;
  Image side;
  side.width = 3 * width;
  side.height = height;
  side.rgba.assign(static_cast<size_t>(side.width) * height * 4, 0);
  int column = 0;
  for (Figure5Variant v : {Figure5Variant::kDry, Figure5Variant::kWet, Figure5Variant::kFixative}) {
    StepWorkspace ws(std::max(1, threads));
    HairModel m;
    HairState s;
    if (Status st = MakeFigure5Scene(v, 1, &ws, &m, &s); !st.ok()) {
      std::fprintf(stderr, "hairsim_figure5: %s\n", st.message().c_str());
      return 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    StepProfile total;
    for (int f = 0; f < frames; ++f) {
      StepProfile p;
      if (Status st = Step(m, StepOptions{}, &ws, &s, &p); !st.ok()) {
        std::fprintf(stderr, "hairsim_figure5: %s\n", st.message().c_str());
        return 1;
      }
      total.Accumulate(p);
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    Vec3 lo = s.local[0], hi = s.local[0];
    double radial = 0;
    for (const Vec3& p : s.local) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      radial += std::hypot(p.x(), p.z());
    }
    std::printf(
        "figure5 %-8s %d wisps x %d strands, %d frames: %.1f ms/frame (%d threads), "
        "bounding volume %.4f m^3, mean radial %.3f m, bonds %zu\n  stages (mean ms):",
        Figure5VariantName(v), m.nwisp, m.nstrand, frames, ms / frames, ws.pool()->threads(),
        (hi - lo).prod(), radial / m.NodeCount(), s.bonds.size());
    for (int k = 0; k < kStageCount; ++k)
      std::printf(" %s %.2f", StageName(static_cast<Stage>(k)), total.stage_ms[k] / frames);
    std::printf("\n");
    // Render the variant from three-quarters front.
    StrandGeometry geometry;
    BuildStrandGeometry(m, s, 4, ws.pool(), &geometry);
    RenderScene scene;
    scene.strands = &geometry;
    scene.body = MakeBodyMesh(m.body, s.head_pose);
    scene.camera = NamedCamera(NamedView::kThreeQuarter, Vec3(0.05, -0.15, 0.0), 1.35);
    scene.width = width;
    scene.height = height;
    Image image;
    RenderTimings rt;
    if (Status st = pool->Render(scene, &image, &rt); !st.ok()) {
      std::fprintf(stderr, "hairsim_figure5: %s\n", st.message().c_str());
      return 1;
    }
    std::printf("  render %dx%d: %.1f ms (shadows %.1f, body %.1f, hair %.1f)\n", width, height,
                rt.total_ms, rt.shadow_ms, rt.body_ms, rt.hair_ms);
    for (int y = 0; y < height; ++y)
      std::copy_n(&image.rgba[static_cast<size_t>(y) * width * 4], width * 4,
                  &side.rgba[(static_cast<size_t>(y) * side.width + column * width) * 4]);
    ++column;
    std::string png;
    if (Status st = EncodePng(image, 1, &png); st.ok()) {
      const std::string ipath = out + "/" + Figure5VariantName(v) + ".png";
      std::ofstream(ipath, std::ios::binary) << png;
      std::printf("  wrote %s\n", ipath.c_str());
    }
    const std::string path = out + "/" + Figure5VariantName(v) + "_nodes.csv";
    FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "hairsim_figure5: cannot write %s\n", path.c_str());
      return 1;
    }
    std::fprintf(f, "wisp,node,gx,gy,gz,lx,ly,lz,radius,wetness,fixative\n");
    for (int w = 0; w < m.nwisp; ++w)
      for (int i = 0; i < m.nnode; ++i) {
        const int n = m.Node(w, i);
        std::fprintf(f, "%d,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f,%.3f\n", w, i, s.x[n].x(),
                     s.x[n].y(), s.x[n].z(), s.local[n].x(), s.local[n].y(), s.local[n].z(),
                     s.radius[n], s.wetness[n], s.fixative[n]);
      }
    std::fclose(f);
    std::printf("  wrote %s\n", path.c_str());
  }
  std::string png;
  if (Status st = EncodePng(side, 1, &png); !st.ok()) {
    std::fprintf(stderr, "hairsim_figure5: %s\n", st.message().c_str());
    return 1;
  }
  const std::string path = out + "/figure5.png";
  std::ofstream(path, std::ios::binary) << png;
  std::printf("wrote %s (dry | wet | fixative)\n", path.c_str());
  return 0;
}

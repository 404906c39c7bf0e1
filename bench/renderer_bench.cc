// Renderer throughput: images/s of nook::Renderer next to two raw GL loops in the same run, on
// the same context kind, with the same camera and view:
//
//   nook       Renderer::Render with the default options (textures, shading, 4x MSAA) into one
//              RenderedImage reused across frames, as `nook render` does: RGB8 pixels in memory.
//   nook_new   the same through the overload that returns a new image every frame: shows what
//              fresh pixel memory costs (page faults; expensive on sandboxed machines like this one).
//   same_work  the GL work that image needs and nothing else: the same mesh and textures uploaded
//              the same way, the same shaders and uniforms (set once), an SRGB8_ALPHA8 target with
//              the same sample count, one draw per material, the MSAA resolve and one glReadPixels
//              (RGBA8, the driver's fastest format) into a buffer reused across frames.
//   minimal    reference only: positions-only program, one draw, single-sample RGBA8, readback.
//
// nook / same_work is nook's own overhead (goal >= 0.8); nook / minimal also contains the GPU cost
// of textures, shading, sRGB and MSAA. The loops take turns frame by frame for `rounds` rounds and
// each keeps its fastest frame, so a burst of load on a shared machine hurts none of them (the
// 1-minute load average is printed before and after). The first frame of same_work is compared with nook's image (max_diff, 0 = identical).
//
// usage: bench_renderer [path/to/tower.obj [rounds [filter]]]
//   defaults: assets/tower/tower.obj, 6 rounds; filter keeps the rows whose "scene WxH backend"
//   contains it (e.g. "tower 5472", "egl").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench/synthetic_terrain.h"
#include "core/camera.h"
#include "core/error.h"
#include "core/mesh_io.h"
#include "core/pose.h"
#include "renderer/gl_context.h"
#include "renderer/gl_scene.h"
#include "renderer/gl_util.h"
#include "renderer/renderer.h"
#include "renderer/shaders.h"

namespace {
using namespace nook;

using bench::MakeTerrain;

float SrgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

Eigen::Matrix4f ModelView(const Mesh& mesh, const Eigen::Isometry3d& world_from_camera) {
  Eigen::Matrix4d origin = Eigen::Matrix4d::Identity();
  origin.block<3, 1>(0, 3) = mesh.origin_m;
  return (OpenGlView(world_from_camera) * origin).cast<float>();
}

// The far plane nook picks (just beyond the farthest bounding-box corner), so depth quantises alike.
double FarPlane(const Mesh& mesh, const Eigen::Isometry3d& world_from_camera, double near_m) {
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  double farthest = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                            (corner & 4) ? hi.z() : lo.z());
    farthest = std::max(farthest, (p - world_from_camera.translation()).norm());
  }
  return std::clamp(farthest * 1.01 + 1.0, near_m * 10, std::max(RenderOptions{}.far_m, near_m * 10));
}

GLuint Renderbuffer(const GladGLContext& gl, int samples, GLenum format, int w, int h) {
  GLuint rbo = 0;
  gl.GenRenderbuffers(1, &rbo);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rbo);
  if (samples > 1) {
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
  } else {
    gl.RenderbufferStorage(GL_RENDERBUFFER, format, w, h);
  }
  return rbo;
}

// A raw GL loop owning its context; Frame() draws and reads back one image.
class GlLoop {
 public:
  explicit GlLoop(RenderBackend backend) : context_(CreateGlContext(backend)), gl_(context_->gl()) {}
  virtual ~GlLoop() = default;
  void MakeCurrent() { context_->MakeCurrent(); }
  virtual void Frame() = 0;
  const std::vector<uint8_t>& rgba() const { return rgba_; }

 protected:
  std::unique_ptr<GlContext> context_;
  const GladGLContext& gl_;
  std::vector<uint8_t> rgba_;
};

// The untextured reference: positions only, one draw call, single-sample RGBA8.
class MinimalLoop : public GlLoop {
 public:
  MinimalLoop(RenderBackend backend, const Mesh& mesh, const Camera& camera, const Eigen::Isometry3d& world_from_camera)
      : GlLoop(backend), w_(camera.width_px), h_(camera.height_px),
        indices_(static_cast<GLsizei>(mesh.triangles.size() * 3)) {
    const char* vertex = "#version 330 core\nlayout(location=0) in vec3 p; uniform mat4 mvp;\n"
                         "void main(){ gl_Position = mvp * vec4(p, 1.0); }\n";
    const char* fragment = "#version 330 core\nout vec4 c; void main(){ c = vec4(0.8, 0.7, 0.6, 1.0); }\n";
    program_ = gl_util::CreateProgram(gl_, vertex, fragment);
    gl_.GenVertexArrays(1, &vao_);
    gl_.BindVertexArray(vao_);
    gl_.GenBuffers(2, buffers_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, buffers_[0]);
    gl_.BufferData(GL_ARRAY_BUFFER, mesh.positions.size() * 12, mesh.positions.data(), GL_STATIC_DRAW);
    gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
    gl_.EnableVertexAttribArray(0);
    gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers_[1]);
    gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, mesh.triangles.size() * 12, mesh.triangles.data(), GL_STATIC_DRAW);
    gl_.GenFramebuffers(1, &fbo_);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    rbo_[0] = Renderbuffer(gl_, 1, GL_RGBA8, w_, h_);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo_[0]);
    rbo_[1] = Renderbuffer(gl_, 1, GL_DEPTH_COMPONENT32F, w_, h_);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rbo_[1]);
    const double near_m = 0.05;
    const Eigen::Matrix4f mvp =
        (camera.OpenGlProjection(near_m, FarPlane(mesh, world_from_camera, near_m)).cast<float>() *
         ModelView(mesh, world_from_camera));
    gl_.UseProgram(program_);
    gl_.UniformMatrix4fv(gl_.GetUniformLocation(program_, "mvp"), 1, GL_FALSE, mvp.data());
    gl_.Viewport(0, 0, w_, h_);
    gl_.Enable(GL_DEPTH_TEST);
    rgba_.resize(static_cast<size_t>(w_) * h_ * 4);
    gl_util::CheckError(gl_, "minimal loop setup");
  }
  ~MinimalLoop() override {
    MakeCurrent();
    gl_.DeleteFramebuffers(1, &fbo_);
    gl_.DeleteRenderbuffers(2, rbo_);
    gl_.DeleteBuffers(2, buffers_);
    gl_.DeleteVertexArrays(1, &vao_);
    gl_.DeleteProgram(program_);
  }
  void Frame() override {
    gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl_.DrawElements(GL_TRIANGLES, indices_, GL_UNSIGNED_INT, nullptr);
    gl_.ReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, rgba_.data());
  }

 private:
  int w_, h_;
  GLsizei indices_;
  GLuint program_ = 0, vao_ = 0, buffers_[2] = {0, 0}, fbo_ = 0, rbo_[2] = {0, 0};
};

// Exactly the GL work of nook's colour image, without nook around it.
class SameWorkLoop : public GlLoop {
 public:
  SameWorkLoop(RenderBackend backend, const Mesh& mesh, const Camera& camera,
               const Eigen::Isometry3d& world_from_camera, int msaa_samples)
      : GlLoop(backend), w_(camera.width_px), h_(camera.height_px), scene_(gl_, mesh) {
    GLint max_samples = 0;
    gl_.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    samples_ = msaa_samples > 1 ? std::min(msaa_samples, static_cast<int>(max_samples)) : 0;
    program_ = gl_util::CreateProgram(gl_, shaders::kColorVertex, shaders::kColorFragment);
    gl_.GenFramebuffers(1, &color_fbo_);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, color_fbo_);
    rbo_[0] = Renderbuffer(gl_, samples_, GL_SRGB8_ALPHA8, w_, h_);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo_[0]);
    rbo_[1] = Renderbuffer(gl_, samples_, GL_DEPTH_COMPONENT32F, w_, h_);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rbo_[1]);
    read_fbo_ = color_fbo_;
    if (samples_ > 1) {
      gl_.GenFramebuffers(1, &resolve_fbo_);
      gl_.BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
      rbo_[2] = Renderbuffer(gl_, 1, GL_SRGB8_ALPHA8, w_, h_);
      gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo_[2]);
      read_fbo_ = resolve_fbo_;
    }
    const RenderOptions defaults;
    const double near_m = defaults.near_m;
    const Eigen::Matrix4f model_view = ModelView(mesh, world_from_camera);
    const Eigen::Matrix4f projection =
        camera.OpenGlProjection(near_m, FarPlane(mesh, world_from_camera, near_m)).cast<float>();
    const Eigen::Vector3f sun =
        (OpenGlView(world_from_camera).block<3, 3>(0, 0) * defaults.sun_direction.normalized()).cast<float>();
    gl_.UseProgram(program_);
    gl_.UniformMatrix4fv(gl_.GetUniformLocation(program_, "model_view"), 1, GL_FALSE, model_view.data());
    gl_.UniformMatrix4fv(gl_.GetUniformLocation(program_, "projection"), 1, GL_FALSE, projection.data());
    gl_.Uniform3f(gl_.GetUniformLocation(program_, "sun_in_view"), sun.x(), sun.y(), sun.z());
    gl_.Uniform1f(gl_.GetUniformLocation(program_, "ambient"), static_cast<float>(defaults.ambient));
    gl_.Uniform1i(gl_.GetUniformLocation(program_, "shading"), 1);
    gl_.Uniform1i(gl_.GetUniformLocation(program_, "orthographic"), 0);
    gl_.Uniform1i(gl_.GetUniformLocation(program_, "diffuse_texture"), 0);
    has_texture_ = gl_.GetUniformLocation(program_, "has_texture");
    diffuse_ = gl_.GetUniformLocation(program_, "diffuse_color");
    const Eigen::Vector3f& bg = defaults.background_rgb;
    gl_.ClearColor(SrgbToLinear(bg.x()), SrgbToLinear(bg.y()), SrgbToLinear(bg.z()), 1.f);
    gl_.Viewport(0, 0, w_, h_);
    gl_.Enable(GL_DEPTH_TEST);
    gl_.DepthFunc(GL_LESS);
    gl_.BindVertexArray(scene_.vertex_array());
    gl_.ActiveTexture(GL_TEXTURE0);
    gl_.ReadBuffer(GL_COLOR_ATTACHMENT0);
    rgba_.resize(static_cast<size_t>(w_) * h_ * 4);
    gl_util::CheckError(gl_, "same-work loop setup");
  }
  ~SameWorkLoop() override {
    MakeCurrent();
    const GLuint fbos[] = {color_fbo_, resolve_fbo_};
    for (GLuint fbo : fbos) if (fbo) gl_.DeleteFramebuffers(1, &fbo);
    for (GLuint rbo : rbo_) if (rbo) gl_.DeleteRenderbuffers(1, &rbo);
    scene_.Destroy(gl_);
    gl_.DeleteProgram(program_);
  }
  void Frame() override {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, color_fbo_);
    gl_.Enable(GL_FRAMEBUFFER_SRGB);
    gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    for (const GlScene::DrawRange& range : scene_.ranges()) {
      gl_.BindTexture(GL_TEXTURE_2D, range.texture);
      gl_.Uniform1i(has_texture_, range.texture ? 1 : 0);
      gl_.Uniform3f(diffuse_, range.diffuse_linear.x(), range.diffuse_linear.y(), range.diffuse_linear.z());
      gl_.DrawElements(GL_TRIANGLES, range.triangle_count * 3, GL_UNSIGNED_INT,
                       reinterpret_cast<const void*>(static_cast<uintptr_t>(range.first_triangle) * 3 * sizeof(uint32_t)));
    }
    if (samples_ > 1) {
      gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
      gl_.BlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    gl_.Disable(GL_FRAMEBUFFER_SRGB);
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, read_fbo_);
    gl_.ReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, rgba_.data());
  }

 private:
  int w_, h_, samples_ = 0;
  GlScene scene_;
  GLuint program_ = 0, color_fbo_ = 0, resolve_fbo_ = 0, read_fbo_ = 0, rbo_[3] = {0, 0, 0};
  GLint has_texture_ = -1, diffuse_ = -1;
};

// Seconds of the fastest frame of each loop; the loops take turns frame by frame.
struct Timings {
  double nook = 1e30, nook_new = 1e30, same_work = 1e30, minimal = 1e30;
};

double SecondsPerFrame(const std::function<void()>& frame, int frames) {
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) frame();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / frames;
}

// The 1-minute load average ("?" where /proc/loadavg cannot be read).
std::string LoadAverage() {
  std::FILE* file = std::fopen("/proc/loadavg", "r");
  if (!file) return "?";
  double load = 0;
  const bool ok = std::fscanf(file, "%lf", &load) == 1;
  std::fclose(file);
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f", load);
  return ok ? text : "?";
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, Mesh>> scenes;
  const fs::path tower = argc > 1 ? fs::path(argv[1]) : fs::path("assets/tower/tower.obj");
  const int rounds = argc > 2 ? std::max(1, std::atoi(argv[2])) : 6;
  const std::string filter = argc > 3 ? argv[3] : "";
  const std::string load_before = LoadAverage();
  if (fs::exists(tower)) {
    scenes.emplace_back("tower", LoadMesh(tower));
  } else {
    std::fprintf(stderr, "note: %s not found, skipping the tower scene\n", tower.c_str());
  }
  scenes.emplace_back("terrain_1M", MakeTerrain(1000000));
  const Camera full = CameraPreset("dji_p4rtk");
  const std::vector<Camera> cameras = {full.Scaled(1920, 1080), full};
  std::printf("%-10s %-10s %-7s %9s %7s %10s %11s %10s %10s %8s  %s\n", "scene", "size", "backend", "triangles",
              "nook/s", "nook_new/s", "same_work/s", "minimal/s", "nook/same", "nook/min", "max_diff");
  std::string devices;
  for (const auto& [name, mesh] : scenes) {
    Eigen::Vector3d lo, hi;
    MeshBounds(mesh, &lo, &hi);
    const Eigen::Vector3d centre = (lo + hi) / 2;
    const double radius = (hi - lo).norm() / 2;
    const Eigen::Isometry3d view = WorldFromCamera({centre - 1.3 * radius * ViewDirection(30, -35), 30, -35});
    for (const Camera& camera : cameras) {
      for (RenderBackend backend : {RenderBackend::kOsmesa, RenderBackend::kEgl}) {
        const std::string row = name + " " + std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px) +
                                " " + RenderBackendName(backend);
        if (row.find(filter) == std::string::npos) continue;
        try {
          RenderOptions options;
          options.backend = backend;
          Renderer renderer(mesh, options);
          if (devices.find(renderer.Description()) == std::string::npos) devices += "  " + renderer.Description() + "\n";
          SameWorkLoop same(backend, mesh, camera, view, options.msaa_samples);
          MinimalLoop minimal(backend, mesh, camera, view);
          // Warm-up (framebuffers, shader variants, first-touch of buffers) and the equality check.
          RenderedImage image;
          renderer.Render(camera, view, RenderRequest{}, &image);
          same.MakeCurrent();
          same.Frame();
          int max_diff = 0;
          for (size_t i = 0, n = static_cast<size_t>(image.width) * image.height; i < n; ++i) {
            for (int c = 0; c < 3; ++c) max_diff = std::max(max_diff, std::abs(image.color[3 * i + c] - same.rgba()[4 * i + c]));
          }
          minimal.MakeCurrent();
          minimal.Frame();
          const int frames = 1;
          Timings best;
          for (int round = 0; round < rounds; ++round) {
            best.nook = std::min(best.nook, SecondsPerFrame([&] { renderer.Render(camera, view, RenderRequest{}, &image); }, frames));
            best.nook_new = std::min(best.nook_new, SecondsPerFrame([&] { renderer.Render(camera, view); }, frames));
            same.MakeCurrent();
            best.same_work = std::min(best.same_work, SecondsPerFrame([&] { same.Frame(); }, frames));
            minimal.MakeCurrent();
            best.minimal = std::min(best.minimal, SecondsPerFrame([&] { minimal.Frame(); }, frames));
          }
          std::printf("%-10s %4dx%-5d %-7s %9d %7.2f %10.2f %11.2f %10.2f %10.2f %8.2f  %d\n", name.c_str(),
                      camera.width_px, camera.height_px, RenderBackendName(backend), mesh.NumTriangles(), 1 / best.nook,
                      1 / best.nook_new, 1 / best.same_work, 1 / best.minimal, best.same_work / best.nook, best.minimal / best.nook,
                      max_diff);
          std::fflush(stdout);
        } catch (const Error& error) {
          std::printf("%-10s %4dx%-5d %-7s unavailable: %s\n", name.c_str(), camera.width_px, camera.height_px,
                      RenderBackendName(backend), error.what());
        }
      }
    }
  }
  std::printf("nook/same = nook / same_work (same GL work without nook; goal >= 0.8); nook/min = nook / minimal "
              "(untextured, single-sample, one draw); fastest of %d frames each. Load average %s -> %s. Devices:\n%s",
              rounds, load_before.c_str(), LoadAverage().c_str(), devices.c_str());
  return 0;
}

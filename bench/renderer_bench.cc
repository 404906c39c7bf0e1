// Renderer throughput: images/s of nook::Renderer (colour, full pipeline: draw, MSAA resolve,
// readback) next to a minimal GL loop (one program, one draw call, glReadPixels) in the same
// context kind and the same run. Prints one row per scene x size x backend and the ratio.
//
// usage: bench_renderer [path/to/tower.obj]   (default: assets/tower/tower.obj when present)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "bench/synthetic_terrain.h"
#include "core/camera.h"
#include "core/error.h"
#include "core/mesh_io.h"
#include "core/pose.h"
#include "renderer/gl_context.h"
#include "renderer/gl_util.h"
#include "renderer/renderer.h"

namespace {
using namespace nook;

using bench::MakeTerrain;

// The bare baseline: positions-only program, one glDrawElements, glReadPixels RGBA8.
double MinimalLoopImagesPerSecond(RenderBackend backend, const Mesh& mesh, const Camera& camera,
                                  const Eigen::Isometry3d& world_from_camera, int frames) {
  auto context = CreateGlContext(backend);
  const GladGLContext& gl = context->gl();
  const char* vertex = "#version 330 core\nlayout(location=0) in vec3 p; uniform mat4 mvp;\n"
                       "void main(){ gl_Position = mvp * vec4(p, 1.0); }\n";
  const char* fragment = "#version 330 core\nout vec4 c; void main(){ c = vec4(0.8, 0.7, 0.6, 1.0); }\n";
  const GLuint program = gl_util::CreateProgram(gl, vertex, fragment);
  GLuint vao, buffers[2];
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  gl.GenBuffers(2, buffers);
  gl.BindBuffer(GL_ARRAY_BUFFER, buffers[0]);
  gl.BufferData(GL_ARRAY_BUFFER, mesh.positions.size() * 12, mesh.positions.data(), GL_STATIC_DRAW);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 12, nullptr);
  gl.EnableVertexAttribArray(0);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[1]);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, mesh.triangles.size() * 12, mesh.triangles.data(), GL_STATIC_DRAW);
  const int w = camera.width_px, h = camera.height_px;
  GLuint fbo, rbo[2];
  gl.GenFramebuffers(1, &fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.GenRenderbuffers(2, rbo);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rbo[0]);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo[0]);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rbo[1]);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rbo[1]);
  Eigen::Matrix4d origin = Eigen::Matrix4d::Identity();
  origin.block<3, 1>(0, 3) = mesh.origin_m;
  const Eigen::Matrix4f mvp = (camera.OpenGlProjection(0.05, 2000) * OpenGlView(world_from_camera) * origin).cast<float>();
  gl.UseProgram(program);
  gl.UniformMatrix4fv(gl.GetUniformLocation(program, "mvp"), 1, GL_FALSE, mvp.data());
  gl.Viewport(0, 0, w, h);
  gl.Enable(GL_DEPTH_TEST);
  std::vector<uint8_t> pixels(static_cast<size_t>(w) * h * 4);
  auto frame = [&] {
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.triangles.size() * 3), GL_UNSIGNED_INT, nullptr);
    gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
  };
  frame();  // warm-up
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) frame();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  gl.DeleteFramebuffers(1, &fbo);
  gl.DeleteRenderbuffers(2, rbo);
  gl.DeleteBuffers(2, buffers);
  gl.DeleteVertexArrays(1, &vao);
  gl.DeleteProgram(program);
  return frames / seconds;
}

double NookImagesPerSecond(RenderBackend backend, const Mesh& mesh, const Camera& camera,
                           const Eigen::Isometry3d& world_from_camera, int frames, bool msaa, std::string* device) {
  RenderOptions options;
  options.backend = backend;
  options.msaa_samples = msaa ? 4 : 0;
  Renderer renderer(mesh, options);
  *device = renderer.Description();
  renderer.Render(camera, world_from_camera);  // warm-up (framebuffers, shader compile)
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) renderer.Render(camera, world_from_camera);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return frames / seconds;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, Mesh>> scenes;
  const fs::path tower = argc > 1 ? fs::path(argv[1]) : fs::path("assets/tower/tower.obj");
  if (fs::exists(tower)) {
    scenes.emplace_back("tower", LoadMesh(tower));
  } else {
    std::fprintf(stderr, "note: %s not found, skipping the tower scene\n", tower.c_str());
  }
  scenes.emplace_back("terrain_1M", MakeTerrain(1000000));
  const Camera full = CameraPreset("dji_p4rtk");
  const std::vector<Camera> cameras = {full.Scaled(1920, 1080), full};
  std::printf("%-11s %-10s %-7s %9s %12s %12s %12s %7s  %s\n", "scene", "size", "backend", "triangles",
              "nook_img/s", "nook_noaa/s", "minimal/s", "ratio", "device");
  for (const auto& [name, mesh] : scenes) {
    Eigen::Vector3d lo, hi;
    MeshBounds(mesh, &lo, &hi);
    const Eigen::Vector3d centre = (lo + hi) / 2;
    const double radius = (hi - lo).norm() / 2;
    const Eigen::Isometry3d view = WorldFromCamera({centre - 1.3 * radius * ViewDirection(30, -35), 30, -35});
    for (const Camera& camera : cameras) {
      for (RenderBackend backend : {RenderBackend::kOsmesa, RenderBackend::kEgl}) {
        try {
          const int frames = camera.width_px > 2000 ? 4 : 10;
          std::string device;
          const double nook_msaa = NookImagesPerSecond(backend, mesh, camera, view, frames, true, &device);
          const double nook_plain = NookImagesPerSecond(backend, mesh, camera, view, frames, false, &device);
          const double minimal = MinimalLoopImagesPerSecond(backend, mesh, camera, view, frames);
          std::printf("%-11s %4dx%-5d %-7s %9d %12.2f %12.2f %12.2f %7.2f  %s\n", name.c_str(), camera.width_px,
                      camera.height_px, RenderBackendName(backend), mesh.NumTriangles(), nook_msaa, nook_plain,
                      minimal, nook_plain / minimal, device.c_str());
          std::fflush(stdout);
        } catch (const Error& error) {
          std::printf("%-11s %4dx%-5d %-7s unavailable: %s\n", name.c_str(), camera.width_px, camera.height_px,
                      RenderBackendName(backend), error.what());
        }
      }
    }
  }
  std::printf("ratio = nook without MSAA / minimal loop (same draw + readback work); nook_img/s includes 4x MSAA\n");
  return 0;
}

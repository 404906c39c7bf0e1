#include "renderer/renderer.h"

#include <algorithm>
#include <cmath>
#include <vector>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/pose.h"
#include "renderer/gl_context.h"
#include "renderer/gl_scene.h"
#include "renderer/gl_util.h"
#include "renderer/shaders.h"

namespace nook {
namespace {

float SrgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// A pinhole camera whose image covers every ray of the distorted camera, at `oversampling` times
// its focal length: render it, then resample into the distorted image. Oversampling keeps the
// nearest-neighbour resampling of ids and depth from shifting edges where the lens magnifies. It is
// odd (3) so that output pixel centres fall on pinhole pixel centres, never on their borders, where
// nearest-neighbour ties would shift every edge by a quarter pixel.
Camera CoveringPinhole(const Camera& camera, double oversampling) {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  bool first = true;
  const int steps = 64;
  for (int i = 0; i <= steps; ++i) {
    for (int side = 0; side < 4; ++side) {
      const double s = static_cast<double>(i) / steps;
      const Eigen::Vector2d pixel = side == 0 ? Eigen::Vector2d(s * camera.width_px, 0)
                                  : side == 1 ? Eigen::Vector2d(s * camera.width_px, camera.height_px)
                                  : side == 2 ? Eigen::Vector2d(0, s * camera.height_px)
                                              : Eigen::Vector2d(camera.width_px, s * camera.height_px);
      const Eigen::Vector3d ray = camera.PixelRay(pixel);
      const double x = ray.x() / ray.z(), y = ray.y() / ray.z();
      x_min = first ? x : std::min(x_min, x);
      x_max = first ? x : std::max(x_max, x);
      y_min = first ? y : std::min(y_min, y);
      y_max = first ? y : std::max(y_max, y);
      first = false;
    }
  }
  Camera pinhole = camera;
  pinhole.distortion = {};
  const double fx = camera.FxPx() * oversampling, fy = camera.FyPx() * oversampling;
  const int margin = 2;
  pinhole.width_px = static_cast<int>(std::ceil((x_max - x_min) * fx)) + 2 * margin;
  pinhole.height_px = static_cast<int>(std::ceil((y_max - y_min) * fy)) + 2 * margin;
  // Keep the pixel pitch: the sensor grows with the image.
  pinhole.sensor_width_mm = camera.PixelWidthMm() / oversampling * pinhole.width_px;
  pinhole.sensor_height_mm = camera.PixelHeightMm() / oversampling * pinhole.height_px;
  pinhole.cx_px = -x_min * fx + margin;
  pinhole.cy_px = -y_min * fy + margin;
  return pinhole;
}

}  // namespace

struct Renderer::Impl {
  std::unique_ptr<GlContext> context;
  const GladGLContext* gl = nullptr;
  Mesh mesh;
  RenderOptions options;
  std::unique_ptr<GlScene> scene;
  GLuint color_program = 0, attribute_program = 0;
  // Uniform locations, looked up once; the options' uniforms are set once at construction.
  struct {
    GLint model_view = -1, projection = -1, sun_in_view = -1, orthographic = -1, has_texture = -1, diffuse = -1;
    GLint world_detail = -1;
  } color_uniforms;
  struct {
    GLint model_view = -1, projection = -1;
  } attribute_uniforms;
  mutable gl_util::Framebuffers framebuffers;
  mutable std::vector<uint8_t> rgba_scratch;   // colour readback, reused across frames
  mutable std::vector<uint32_t> id_scratch;    // ids when only depth or normals are requested
  int max_renderbuffer = 0;
  int max_samples = 0;
  Eigen::Vector3d bounds_min, bounds_max;
  Eigen::Vector3f clear_linear;  // the background in the sRGB target's linear encoding

  ~Impl() {
    if (!context) return;
    context->MakeCurrent();
    framebuffers.Destroy(*gl);
    if (scene) scene->Destroy(*gl);
    if (color_program) gl->DeleteProgram(color_program);
    if (attribute_program) gl->DeleteProgram(attribute_program);
  }

  // Reads the bound read framebuffer's colour attachment as tightly packed RGB8 into `rgb`.
  // RGBA8 is the drivers' direct path (on llvmpipe a memcpy: 15 ms at 20 MP, where GL_RGB costs
  // 50-65 ms in Mesa's generic conversion), so read that into a reused buffer and drop alpha here
  // (5 ms at 20 MP).
  void ReadColor(int w, int h, std::vector<uint8_t>* rgb) const {
    const GladGLContext& g = *gl;
    const size_t n = static_cast<size_t>(w) * h;
    rgba_scratch.resize(n * 4);
    rgb->resize(n * 3);
    g.PixelStorei(GL_PACK_ALIGNMENT, 4);
    g.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba_scratch.data());
    const uint8_t* src = rgba_scratch.data();
    uint8_t* dst = rgb->data();
    for (size_t i = 0; i < n; ++i, src += 4, dst += 3) {
      dst[0] = src[0];
      dst[1] = src[1];
      dst[2] = src[2];
    }
  }

  void EnsureFramebuffers(int width, int height) const {
    const int samples = options.msaa_samples > 1 ? std::min(options.msaa_samples, max_samples) : 0;
    if (framebuffers.width == width && framebuffers.height == height && framebuffers.samples == samples) return;
    framebuffers.Destroy(*gl);
    framebuffers.Create(*gl, width, height, samples);
  }

  // Model-view composed in double relative to the camera, then rounded to float once: vertices
  // stay small (relative to the mesh origin) and so does the translation (camera-relative origin).
  Eigen::Matrix4f ModelView(const Eigen::Isometry3d& world_from_camera) const {
    Eigen::Matrix4d origin = Eigen::Matrix4d::Identity();
    origin.block<3, 1>(0, 3) = mesh.origin_m;
    return (OpenGlView(world_from_camera) * origin).cast<float>();
  }

  void NearFar(const Eigen::Isometry3d& world_from_camera, double* near_m, double* far_m) const {
    const Eigen::Vector3d centre = world_from_camera.translation();
    double farthest = 0;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p((corner & 1) ? bounds_max.x() : bounds_min.x(),
                              (corner & 2) ? bounds_max.y() : bounds_min.y(),
                              (corner & 4) ? bounds_max.z() : bounds_min.z());
      farthest = std::max(farthest, (p - centre).norm());
    }
    *near_m = options.near_m;
    *far_m = std::clamp(farthest * 1.01 + 1.0, *near_m * 10, std::max(options.far_m, *near_m * 10));
  }

  void RenderPinhole(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                     const RenderRequest& request, RenderedImage* out) const {
    double near_m, far_m;
    NearFar(world_from_camera, &near_m, &far_m);
    RenderView(camera.width_px, camera.height_px, world_from_camera,
               camera.OpenGlProjection(near_m, far_m).cast<float>(), false, request, out);
  }

  // Draws both passes with a camera frame (OpenCV axes) and a GL projection of the eye frame.
  void RenderView(int w, int h, const Eigen::Isometry3d& world_from_camera, const Eigen::Matrix4f& projection,
                  bool orthographic, const RenderRequest& request, RenderedImage* out) const {
    const GladGLContext& g = *gl;
    if (w > max_renderbuffer || h > max_renderbuffer) {
      throw Error("image " + std::to_string(w) + " x " + std::to_string(h) + " exceeds this context's limit of " +
                  std::to_string(max_renderbuffer) + " px");
    }
    EnsureFramebuffers(w, h);
    const Eigen::Matrix4f model_view = ModelView(world_from_camera);
    out->width = w;
    out->height = h;
    g.Viewport(0, 0, w, h);
    g.Enable(GL_DEPTH_TEST);
    g.DepthFunc(GL_LESS);
    g.Disable(GL_CULL_FACE);
    g.BindVertexArray(scene->vertex_array());

    if (request.color) {
      g.BindFramebuffer(GL_FRAMEBUFFER, framebuffers.color_fbo);
      g.Enable(GL_FRAMEBUFFER_SRGB);
      g.ClearColor(clear_linear.x(), clear_linear.y(), clear_linear.z(), 1.f);
      g.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      g.UseProgram(color_program);
      g.UniformMatrix4fv(color_uniforms.model_view, 1, GL_FALSE, model_view.data());
      g.UniformMatrix4fv(color_uniforms.projection, 1, GL_FALSE, projection.data());
      const Eigen::Vector3f sun = (OpenGlView(world_from_camera).block<3, 3>(0, 0) *
                                   options.sun_direction.normalized()).cast<float>();
      g.Uniform3f(color_uniforms.sun_in_view, sun.x(), sun.y(), sun.z());
      g.Uniform1i(color_uniforms.orthographic, orthographic ? 1 : 0);
      g.ActiveTexture(GL_TEXTURE0);
      for (const GlScene::DrawRange& range : scene->ranges()) {
        g.Uniform1i(color_uniforms.has_texture, range.texture ? 1 : 0);
        g.Uniform1i(color_uniforms.world_detail, options.world_detail && range.world_detail ? 1 : 0);
        g.BindTexture(GL_TEXTURE_2D, range.texture);
        g.Uniform3f(color_uniforms.diffuse, range.diffuse_linear.x(), range.diffuse_linear.y(), range.diffuse_linear.z());
        g.DrawElements(GL_TRIANGLES, range.triangle_count * 3, GL_UNSIGNED_INT,
                       reinterpret_cast<const void*>(static_cast<uintptr_t>(range.first_triangle) * 3 * sizeof(uint32_t)));
      }
      g.BindTexture(GL_TEXTURE_2D, 0);
      if (framebuffers.samples > 1) {
        g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffers.resolve_fbo);
        g.BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        g.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffers.resolve_fbo);
      }
      // Read the stored sRGB bytes, not decoded values.
      g.Disable(GL_FRAMEBUFFER_SRGB);
      g.ReadBuffer(GL_COLOR_ATTACHMENT0);
      ReadColor(w, h, &out->color);
      gl_util::CheckError(g, "colour pass");
    } else {
      out->color.clear();
    }

    if (request.depth || request.triangle_id || request.normal) {
      g.BindFramebuffer(GL_FRAMEBUFFER, framebuffers.attribute_fbo);
      const GLuint zero_id[4] = {0, 0, 0, 0};
      const GLfloat zero_depth[4] = {0, 0, 0, 0};
      g.ClearBufferuiv(GL_COLOR, 0, zero_id);
      g.ClearBufferfv(GL_COLOR, 1, zero_depth);
      g.Clear(GL_DEPTH_BUFFER_BIT);
      g.UseProgram(attribute_program);
      g.UniformMatrix4fv(attribute_uniforms.model_view, 1, GL_FALSE, model_view.data());
      g.UniformMatrix4fv(attribute_uniforms.projection, 1, GL_FALSE, projection.data());
      g.DrawElements(GL_TRIANGLES, scene->num_triangles() * 3, GL_UNSIGNED_INT, nullptr);
      g.PixelStorei(GL_PACK_ALIGNMENT, 4);
      const size_t n = static_cast<size_t>(w) * h;
      std::vector<uint32_t>& ids = request.triangle_id ? out->triangle_id : id_scratch;
      ids.resize(n);
      g.ReadBuffer(GL_COLOR_ATTACHMENT0);
      g.ReadPixels(0, 0, w, h, GL_RED_INTEGER, GL_UNSIGNED_INT, ids.data());
      for (uint32_t& id : ids) {
        if (id) id = static_cast<uint32_t>(scene->MeshTriangle(static_cast<int>(id) - 1)) + 1;
      }
      if (request.depth) {
        out->depth.resize(n);
        g.ReadBuffer(GL_COLOR_ATTACHMENT1);
        g.ReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, out->depth.data());
      }
      if (request.normal) {
        out->normal.assign(n * 3, 0.f);
        for (size_t i = 0; i < n; ++i) {
          if (!ids[i]) continue;
          const Eigen::Vector3f normal = mesh.FaceNormal(static_cast<int>(ids[i]) - 1).cast<float>();
          out->normal[3 * i] = normal.x();
          out->normal[3 * i + 1] = normal.y();
          out->normal[3 * i + 2] = normal.z();
        }
      }
      gl_util::CheckError(g, "attribute pass");
    }
    if (!request.triangle_id) out->triangle_id.clear();
    if (!request.depth) out->depth.clear();
    if (!request.normal) out->normal.clear();
    g.BindFramebuffer(GL_FRAMEBUFFER, 0);
    g.BindVertexArray(0);
    g.UseProgram(0);
  }
};

namespace {

// Resamples the covering pinhole render into the distorted image: bilinear for colour, nearest
// for depth, ids and normals (they must never blend).
RenderedImage Distort(const RenderedImage& pinhole_image, const Camera& pinhole, const Camera& camera) {
  const int w = camera.width_px, h = camera.height_px;
  cv::Mat map_x(h, w, CV_32F), map_y(h, w, CV_32F);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d ray = camera.PixelRay(Eigen::Vector2d(u + 0.5, v + 0.5));
      const Eigen::Vector2d p = pinhole.Project(ray);
      // cv::remap addresses pixel centres at integers (OpenCV convention).
      map_x.at<float>(v, u) = static_cast<float>(p.x() - 0.5);
      map_y.at<float>(v, u) = static_cast<float>(p.y() - 0.5);
    }
  }
  RenderedImage out;
  out.width = w;
  out.height = h;
  const int pw = pinhole_image.width, ph = pinhole_image.height;
  if (!pinhole_image.color.empty()) {
    const cv::Mat source(ph, pw, CV_8UC3, const_cast<uint8_t*>(pinhole_image.color.data()));
    cv::Mat result;
    cv::remap(source, result, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    out.color.assign(result.data, result.data + static_cast<size_t>(w) * h * 3);
  }
  auto nearest = [&](const auto& source, auto& target, int channels) {
    if (source.empty()) return;
    target.assign(static_cast<size_t>(w) * h * channels, 0);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const int x = static_cast<int>(std::lround(map_x.at<float>(v, u)));
        const int y = static_cast<int>(std::lround(map_y.at<float>(v, u)));
        if (x < 0 || y < 0 || x >= pw || y >= ph) continue;
        for (int c = 0; c < channels; ++c) {
          target[(static_cast<size_t>(v) * w + u) * channels + c] = source[(static_cast<size_t>(y) * pw + x) * channels + c];
        }
      }
    }
  };
  nearest(pinhole_image.depth, out.depth, 1);
  nearest(pinhole_image.triangle_id, out.triangle_id, 1);
  nearest(pinhole_image.normal, out.normal, 3);
  return out;
}

}  // namespace

Renderer::Renderer(const Mesh& mesh, const RenderOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->context = CreateGlContext(options.backend);
  impl_->gl = &impl_->context->gl();
  impl_->mesh = mesh;
  impl_->options = options;
  const GladGLContext& g = *impl_->gl;
  g.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &impl_->max_renderbuffer);
  g.GetIntegerv(GL_MAX_SAMPLES, &impl_->max_samples);
  GLint max_viewport[2] = {0, 0};
  g.GetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
  impl_->max_renderbuffer = std::min({impl_->max_renderbuffer, max_viewport[0], max_viewport[1]});
  impl_->color_program = gl_util::CreateProgram(g, shaders::kColorVertex, shaders::kColorFragment);
  impl_->attribute_program = gl_util::CreateProgram(g, shaders::kAttributeVertex, shaders::kAttributeFragment);
  const GLuint color = impl_->color_program, attribute = impl_->attribute_program;
  impl_->color_uniforms = {g.GetUniformLocation(color, "model_view"), g.GetUniformLocation(color, "projection"),
                           g.GetUniformLocation(color, "sun_in_view"), g.GetUniformLocation(color, "orthographic"),
                           g.GetUniformLocation(color, "has_texture"), g.GetUniformLocation(color, "diffuse_color"),
                           g.GetUniformLocation(color, "world_detail")};
  impl_->attribute_uniforms = {g.GetUniformLocation(attribute, "model_view"),
                               g.GetUniformLocation(attribute, "projection")};
  g.UseProgram(color);
  g.Uniform1f(g.GetUniformLocation(color, "ambient"), static_cast<float>(options.ambient));
  g.Uniform1i(g.GetUniformLocation(color, "shading"), options.shading ? 1 : 0);
  g.Uniform1i(g.GetUniformLocation(color, "diffuse_texture"), 0);
  g.Uniform1f(g.GetUniformLocation(color, "world_detail_contrast"), static_cast<float>(options.world_detail_contrast));
  g.UseProgram(0);
  const Eigen::Vector3f& bg = options.background_rgb;
  impl_->clear_linear = Eigen::Vector3f(SrgbToLinear(bg.x()), SrgbToLinear(bg.y()), SrgbToLinear(bg.z()));
  impl_->scene = std::make_unique<GlScene>(g, impl_->mesh);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (const Eigen::Vector3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (mesh.positions.empty()) lo = hi = Eigen::Vector3f::Zero();
  impl_->bounds_min = mesh.origin_m + lo.cast<double>();
  impl_->bounds_max = mesh.origin_m + hi.cast<double>();
  NOOK_LOG(kDebug) << "renderer: " << impl_->context->Description();
}

Renderer::~Renderer() = default;

RenderedImage Renderer::Render(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                               const RenderRequest& request) const {
  RenderedImage image;
  Render(camera, world_from_camera, request, &image);
  return image;
}

void Renderer::Render(const Camera& camera, const Eigen::Isometry3d& world_from_camera, const RenderRequest& request,
                      RenderedImage* image) const {
  NOOK_CHECK(image != nullptr) << "Render needs an output image";
  camera.Validate();
  impl_->context->MakeCurrent();
  if (camera.distortion.IsZero()) {
    impl_->RenderPinhole(camera, world_from_camera, request, image);
    return;
  }
  Camera pinhole = CoveringPinhole(camera, 3.0);
  const double megapixels = 1e-6 * pinhole.width_px * pinhole.height_px;
  if (std::max(pinhole.width_px, pinhole.height_px) > impl_->max_renderbuffer || megapixels > 64) {
    pinhole = CoveringPinhole(camera, 1.0);  // large images: no oversampling (edges within ~0.3 px)
  }
  RenderedImage pinhole_image;
  impl_->RenderPinhole(pinhole, world_from_camera, request, &pinhole_image);
  *image = Distort(pinhole_image, pinhole, camera);
}

OrthographicView OrthographicView::TopDown(double x0, double y0, double x1, double y1, double z,
                                           double pixel_size_m) {
  OrthographicView view;
  view.corner_m = Eigen::Vector3d(x0, y1, z);
  view.right = Eigen::Vector3d::UnitX();
  view.down = -Eigen::Vector3d::UnitY();
  view.pixel_size_m = pixel_size_m;
  view.width_px = static_cast<int>(std::lround((x1 - x0) / pixel_size_m));
  view.height_px = static_cast<int>(std::lround((y1 - y0) / pixel_size_m));
  return view;
}

RenderedImage Renderer::RenderOrthographic(const OrthographicView& view, const RenderRequest& request) const {
  NOOK_CHECK(view.width_px > 0 && view.height_px > 0 && view.pixel_size_m > 0) << "empty orthographic view";
  NOOK_CHECK(std::abs(view.right.norm() - 1) < 1e-9 && std::abs(view.down.norm() - 1) < 1e-9 &&
             std::abs(view.right.dot(view.down)) < 1e-9) << "orthographic axes must be orthonormal";
  impl_->context->MakeCurrent();
  // The camera frame sits on the image plane at the corner: x right, y down, z forward.
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear().col(0) = view.right;
  world_from_camera.linear().col(1) = view.down;
  world_from_camera.linear().col(2) = view.forward();
  world_from_camera.translation() = view.corner_m;
  // Eye (GL) = (x, -y, -z). NDC x = 2x/W' - 1 with W' = width * size; NDC y = 2y/H' - 1 (rows
  // top-first, as for the perspective projection); depth in [0, range] -> NDC z in [-1, 1].
  const double w = view.width_px * view.pixel_size_m, h = view.height_px * view.pixel_size_m;
  const double range = view.depth_range_m;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = 2 / w;
  projection(0, 3) = -1;
  projection(1, 1) = -2 / h;
  projection(1, 3) = -1;
  projection(2, 2) = -2 / range;
  projection(2, 3) = -1;
  projection(3, 3) = 1;
  RenderedImage image;
  impl_->RenderView(view.width_px, view.height_px, world_from_camera, projection.cast<float>(), true, request,
                    &image);
  return image;
}

RenderBackend Renderer::backend() const { return impl_->context->backend(); }
std::string Renderer::Description() const { return impl_->context->Description(); }
int Renderer::MaxImageSize() const { return impl_->max_renderbuffer; }

}  // namespace nook

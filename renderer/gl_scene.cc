#include "renderer/gl_scene.h"

#include <algorithm>
#include <new>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/logging.h"
#include "renderer/gl_util.h"
#include "renderer/world_detail.h"

namespace nook {
namespace {

float SrgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// Loads an image file as an sRGB texture with mipmaps; 0 when it cannot be read.
GLuint LoadTexture(const GladGLContext& gl, const std::string& path, int max_size) {
  cv::Mat image;
  // A texture that cannot be decoded (corrupt, over OpenCV's 2^30-pixel limit, more than memory
  // holds) costs its colour, never the render: the material colour stands in (issue #18).
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);
    if (!image.empty()) {
      if (image.cols > max_size || image.rows > max_size) {
        const double scale = static_cast<double>(max_size) / std::max(image.cols, image.rows);
        cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
      }
      cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
      // OBJ/glTF-as-loaded UVs have v = 0 at the bottom of the picture; GL's t = 0 is the first row.
      cv::flip(image, image, 0);
    }
  } catch (const cv::Exception& error) {
    NOOK_LOG(kWarning) << "texture cannot be decoded (" << error.err << "), using the material colour: " << path;
    return 0;
  } catch (const std::bad_alloc&) {
    NOOK_LOG(kWarning) << "texture too large for memory, using the material colour: " << path;
    return 0;
  }
  if (image.empty()) {
    NOOK_LOG(kWarning) << "texture cannot be read, using the material colour: " << path;
    return 0;
  }
  GLuint texture = 0;
  gl.GenTextures(1, &texture);
  gl.BindTexture(GL_TEXTURE_2D, texture);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl.PixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(image.step / 3));
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8, image.cols, image.rows, 0, GL_RGB, GL_UNSIGNED_BYTE, image.data);
  gl.PixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  gl.GenerateMipmap(GL_TEXTURE_2D);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  gl_util::CheckError(gl, "uploading a texture");
  return texture;
}

}  // namespace

GlScene::GlScene(const GladGLContext& gl, const Mesh& mesh) {
  // Group triangles by material (stable, so the order inside a material is the mesh order).
  draw_to_mesh_.resize(mesh.triangles.size());
  std::iota(draw_to_mesh_.begin(), draw_to_mesh_.end(), 0);
  std::stable_sort(draw_to_mesh_.begin(), draw_to_mesh_.end(),
                   [&](int a, int b) { return mesh.triangle_material[a] < mesh.triangle_material[b]; });
  std::vector<uint32_t> indices;
  indices.reserve(mesh.triangles.size() * 3);
  for (int t : draw_to_mesh_) {
    for (int k = 0; k < 3; ++k) indices.push_back(static_cast<uint32_t>(mesh.triangles[t][k]));
  }

  GLint max_texture = 4096;
  gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
  std::vector<GLuint> texture_of_material(mesh.materials.size(), 0);
  std::vector<bool> detail_of_material(mesh.materials.size(), false);
  for (size_t m = 0; m < mesh.materials.size(); ++m) {
    const Material& material = mesh.materials[m];
    if (material.diffuse_texture.empty()) continue;
    if (!material.diffuse_texture_found) {
      NOOK_LOG(kWarning) << "texture missing, using the material colour: " << material.diffuse_texture;
      continue;
    }
    texture_of_material[m] = LoadTexture(gl, material.diffuse_texture, max_texture);
    if (texture_of_material[m]) textures_.push_back(texture_of_material[m]);
    detail_of_material[m] = texture_of_material[m] && TextureAsksForWorldDetail(material.diffuse_texture);
  }
  for (size_t i = 0; i < draw_to_mesh_.size();) {
    const int material = mesh.triangle_material[draw_to_mesh_[i]];
    size_t end = i;
    while (end < draw_to_mesh_.size() && mesh.triangle_material[draw_to_mesh_[end]] == material) ++end;
    DrawRange range;
    range.material = material;
    range.first_triangle = static_cast<int>(i);
    range.triangle_count = static_cast<int>(end - i);
    range.texture = mesh.uvs.empty() ? 0 : texture_of_material[material];
    range.world_detail = range.texture && detail_of_material[material];
    const Eigen::Vector3f& kd = mesh.materials[material].diffuse_rgb;
    range.diffuse_linear = Eigen::Vector3f(SrgbToLinear(kd.x()), SrgbToLinear(kd.y()), SrgbToLinear(kd.z()));
    ranges_.push_back(range);
    i = end;
  }

  gl.GenVertexArrays(1, &vertex_array_);
  gl.BindVertexArray(vertex_array_);
  gl.GenBuffers(4, buffers_);
  const size_t n = mesh.positions.size();
  gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[0]);
  gl.BufferData(GL_ARRAY_BUFFER, n * sizeof(Eigen::Vector3f), mesh.positions.data(), GL_STATIC_DRAW);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
  gl.EnableVertexAttribArray(0);
  // Absent attributes become constant vertex attributes (uv 0, colour white).
  if (!mesh.uvs.empty()) {
    gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[1]);
    gl.BufferData(GL_ARRAY_BUFFER, n * sizeof(Eigen::Vector2f), mesh.uvs.data(), GL_STATIC_DRAW);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector2f), nullptr);
    gl.EnableVertexAttribArray(1);
  } else {
    gl.VertexAttrib2f(1, 0.f, 0.f);
  }
  if (!mesh.colors.empty()) {
    gl.BindBuffer(GL_ARRAY_BUFFER, buffers_[2]);
    gl.BufferData(GL_ARRAY_BUFFER, n * sizeof(Eigen::Vector3f), mesh.colors.data(), GL_STATIC_DRAW);
    gl.VertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
    gl.EnableVertexAttribArray(2);
  } else {
    gl.VertexAttrib3f(2, 1.f, 1.f, 1.f);
  }
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers_[3]);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(uint32_t), indices.data(), GL_STATIC_DRAW);
  gl.BindVertexArray(0);
  gl_util::CheckError(gl, "uploading the mesh");
}

void GlScene::Destroy(const GladGLContext& gl) {
  if (vertex_array_) gl.DeleteVertexArrays(1, &vertex_array_);
  gl.DeleteBuffers(4, buffers_);
  if (!textures_.empty()) gl.DeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
  vertex_array_ = 0;
  textures_.clear();
}

}  // namespace nook

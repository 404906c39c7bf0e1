// Internal: the proxy mesh uploaded to a GL context: buffers, one draw range per material, and
// sRGB mipmapped textures.
#pragma once

#include <glad/gl.h>

#include <vector>

#include "core/mesh.h"

namespace nook {

class GlScene {
 public:
  // Uploads `mesh` through `gl` (the context must be current). Missing or unreadable textures fall
  // back to the material colour with a warning. Each textured range notes whether its texture asks
  // for world-space detail.
  GlScene(const GladGLContext& gl, const Mesh& mesh);
  void Destroy(const GladGLContext& gl);

  struct DrawRange {
    int material = 0;
    int first_triangle = 0;  // in draw order
    int triangle_count = 0;
    GLuint texture = 0;      // 0 when untextured
    bool world_detail = false;  // the texture asks for world-space detail (world_detail.h)
    Eigen::Vector3f diffuse_linear = Eigen::Vector3f::Ones();
  };

  GLuint vertex_array() const { return vertex_array_; }
  const std::vector<DrawRange>& ranges() const { return ranges_; }
  int num_triangles() const { return static_cast<int>(draw_to_mesh_.size()); }
  // Triangles are drawn grouped by material; this maps a draw index back to Mesh::triangles.
  int MeshTriangle(int draw_index) const { return draw_to_mesh_[draw_index]; }

 private:
  GLuint vertex_array_ = 0;
  GLuint buffers_[4] = {0, 0, 0, 0};  // positions, uvs, colours, indices
  std::vector<GLuint> textures_;
  std::vector<DrawRange> ranges_;
  std::vector<int> draw_to_mesh_;
};

}  // namespace nook

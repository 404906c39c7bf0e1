#include "renderer/shaders.h"

namespace nook::shaders {

const char* const kColorVertex = R"(#version 330 core
layout(location = 0) in vec3 position;   // relative to the mesh origin
layout(location = 1) in vec2 uv;
layout(location = 2) in vec3 color;      // linear
uniform mat4 model_view;                 // composed in double on the CPU (camera-relative)
uniform mat4 projection;
out vec3 view_position;
out vec2 texture_uv;
out vec3 vertex_color;
void main() {
  vec4 eye = model_view * vec4(position, 1.0);
  view_position = eye.xyz;
  texture_uv = uv;
  vertex_color = color;
  gl_Position = projection * eye;
}
)";

const char* const kColorFragment = R"(#version 330 core
in vec3 view_position;
in vec2 texture_uv;
in vec3 vertex_color;
uniform sampler2D diffuse_texture;       // sRGB texture: sampled values are linear
uniform bool has_texture;
uniform vec3 diffuse_color;              // linear
uniform bool shading;
uniform vec3 sun_in_view;                // unit, toward the sun
uniform float ambient;
uniform bool orthographic;               // the camera direction is +Z (eye) everywhere
out vec4 fragment_color;
void main() {
  vec3 albedo = diffuse_color * vertex_color;
  if (has_texture) albedo = texture(diffuse_texture, texture_uv).rgb * vertex_color;
  vec3 radiance = albedo;
  if (shading) {
    // Flat face normal from screen derivatives, turned toward the camera (two-sided lighting).
    vec3 normal = normalize(cross(dFdx(view_position), dFdy(view_position)));
    vec3 to_camera = orthographic ? vec3(0.0, 0.0, 1.0) : -view_position;
    if (dot(normal, to_camera) < 0.0) normal = -normal;
    radiance = albedo * (ambient + (1.0 - ambient) * max(dot(normal, sun_in_view), 0.0));
  }
  fragment_color = vec4(radiance, 1.0);
}
)";

const char* const kAttributeVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 model_view;
uniform mat4 projection;
out float eye_depth;
void main() {
  vec4 eye = model_view * vec4(position, 1.0);
  eye_depth = -eye.z;                    // GL eye looks down -Z: z-depth along the optical axis
  gl_Position = projection * eye;
}
)";

const char* const kAttributeFragment = R"(#version 330 core
in float eye_depth;
layout(location = 0) out uint triangle_id;
layout(location = 1) out float depth;
void main() {
  triangle_id = uint(gl_PrimitiveID) + 1u;  // 0 stays "no surface"
  depth = eye_depth;
}
)";

}  // namespace nook::shaders

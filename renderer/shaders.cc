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
out vec3 model_position;                 // world detail's noise domain
void main() {
  vec4 eye = model_view * vec4(position, 1.0);
  view_position = eye.xyz;
  model_position = position;
  texture_uv = uv;
  vertex_color = color;
  gl_Position = projection * eye;
}
)";

const char* const kColorFragment = R"(#version 330 core
in vec3 view_position;
in vec2 texture_uv;
in vec3 vertex_color;
in vec3 model_position;                  // relative to the mesh origin, metres
uniform sampler2D diffuse_texture;       // sRGB texture: sampled values are linear
uniform bool has_texture;
uniform vec3 diffuse_color;              // linear
uniform bool shading;
uniform vec3 sun_in_view;                // unit, toward the sun
uniform float ambient;
uniform bool orthographic;               // the camera direction is +Z (eye) everywhere
uniform bool world_detail;               // this material asks for world-space detail
uniform float world_detail_contrast;     // amplitude of each octave
out vec4 fragment_color;

// lowbias32 (C. Wellons): a well-mixed 32-bit integer hash.
uint Mix(uint h) {
  h ^= h >> 16; h *= 0x7feb352du;
  h ^= h >> 15; h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}
float LatticeValue(ivec3 cell, uint seed) {
  uvec3 c = uvec3(cell);
  uint h = Mix(seed ^ Mix(c.x ^ Mix(c.y ^ Mix(c.z))));
  return float(h >> 8) * (1.0 / 16777216.0);
}
// Value noise in [0, 1] with quintic interpolation between hashed lattice values.
float ValueNoise(vec3 p, uint seed) {
  vec3 base = floor(p);
  vec3 f = p - base;
  vec3 w = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
  ivec3 c = ivec3(base);
  float x00 = mix(LatticeValue(c, seed), LatticeValue(c + ivec3(1, 0, 0), seed), w.x);
  float x10 = mix(LatticeValue(c + ivec3(0, 1, 0), seed), LatticeValue(c + ivec3(1, 1, 0), seed), w.x);
  float x01 = mix(LatticeValue(c + ivec3(0, 0, 1), seed), LatticeValue(c + ivec3(1, 0, 1), seed), w.x);
  float x11 = mix(LatticeValue(c + ivec3(0, 1, 1), seed), LatticeValue(c + ivec3(1, 1, 1), seed), w.x);
  return mix(mix(x00, x10, w.y), mix(x01, x11, w.y), w.z);
}
// Brightness factor from octaves of 2 m down to 1.6 cm. Octaves under ~2 pixels fade out: they
// would alias into a pattern that differs between views.
float WorldDetail(vec3 p) {
  vec3 dx = dFdx(p), dy = dFdy(p);
  float pixel_m = max(sqrt(max(dot(dx, dx), dot(dy, dy))), 1e-6);
  float sum = 0.0;
  float scale_m = 2.0;
  for (int octave = 0; octave < 8; ++octave) {
    float fade = clamp(scale_m / pixel_m - 1.5, 0.0, 1.0);
    // The lattice is offset per octave so that no two octaves share a cell corner at the origin.
    vec3 q = p / scale_m + vec3(0.37, 0.71, 0.13) * float(octave);
    sum += fade * (2.0 * ValueNoise(q, uint(octave) * 0x9e3779b9u + 1u) - 1.0);
    scale_m *= 0.5;
  }
  return clamp(1.0 + world_detail_contrast * sum, 0.3, 1.8);
}

void main() {
  vec3 albedo = diffuse_color * vertex_color;
  if (has_texture) albedo = texture(diffuse_texture, texture_uv).rgb * vertex_color;
  if (world_detail) albedo *= WorldDetail(model_position);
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

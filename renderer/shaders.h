// GLSL 3.30 core sources of the renderer's two passes.
#pragma once

namespace nook::shaders {

// Colour pass: textured, vertex-coloured, world-space detail where a material asks for it
// (world_detail.h), sun + ambient, linear output into an sRGB target.
extern const char* const kColorVertex;
extern const char* const kColorFragment;
// Attribute pass (never multisampled): triangle id and z-depth of the nearest surface.
extern const char* const kAttributeVertex;
extern const char* const kAttributeFragment;

}  // namespace nook::shaders

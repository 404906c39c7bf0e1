// Which off-screen OpenGL context backend renders (public: no EGL/OSMesa/GL types here).
#pragma once

#include <string>
#include <vector>

namespace nook {

enum class RenderBackend { kAuto, kEgl, kOsmesa };

// "auto", "egl", "osmesa" <-> RenderBackend; ParseRenderBackend throws nook::InputError.
RenderBackend ParseRenderBackend(const std::string& name);
const char* RenderBackendName(RenderBackend backend);

// The concrete backends this machine can create a GL 3.3 core context with, in `auto` preference
// order (EGL first: it reaches a GPU where there is one). Tries to create each once.
std::vector<RenderBackend> AvailableRenderBackends();

}  // namespace nook

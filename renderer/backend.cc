#include "renderer/backend.h"

#include "core/error.h"
#include "core/logging.h"
#include "renderer/gl_context.h"

namespace nook {

RenderBackend ParseRenderBackend(const std::string& name) {
  if (name == "auto") return RenderBackend::kAuto;
  if (name == "egl") return RenderBackend::kEgl;
  if (name == "osmesa") return RenderBackend::kOsmesa;
  throw InputError("unknown render backend \"" + name + "\" (auto, egl, osmesa)");
}

const char* RenderBackendName(RenderBackend backend) {
  switch (backend) {
    case RenderBackend::kAuto: return "auto";
    case RenderBackend::kEgl: return "egl";
    case RenderBackend::kOsmesa: return "osmesa";
  }
  return "?";
}

std::vector<RenderBackend> AvailableRenderBackends() {
  std::vector<RenderBackend> available;
  for (RenderBackend backend : {RenderBackend::kEgl, RenderBackend::kOsmesa}) {
    try {
      CreateGlContext(backend);
      available.push_back(backend);
    } catch (const Error& error) {
      NOOK_LOG(kDebug) << RenderBackendName(backend) << " unavailable: " << error.what();
    }
  }
  return available;
}

std::unique_ptr<GlContext> CreateGlContext(RenderBackend backend) {
  switch (backend) {
    case RenderBackend::kEgl: return CreateEglContext();
    case RenderBackend::kOsmesa: return CreateOsmesaContext();
    case RenderBackend::kAuto: break;
  }
  std::string reasons;
  for (RenderBackend candidate : {RenderBackend::kEgl, RenderBackend::kOsmesa}) {
    try {
      return CreateGlContext(candidate);
    } catch (const Error& error) {
      reasons += std::string(reasons.empty() ? "" : "; ") + RenderBackendName(candidate) + ": " + error.what();
    }
  }
  throw Error("no off-screen OpenGL 3.3 context could be created (" + reasons + ")");
}

}  // namespace nook

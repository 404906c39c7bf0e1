// Internal: a current-able off-screen GL 3.3 core context and its own GL function table.
// One class per platform (EGL, OSMesa); the renderer draws through `gl()` of whichever is current.
#pragma once

#include <glad/gl.h>

#include <memory>
#include <string>

#include "renderer/backend.h"

namespace nook {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Makes this context current on the calling thread.
  virtual void MakeCurrent() = 0;
  // "EGL device 0 (NVIDIA ...)", "OSMesa llvmpipe"; for logs and benchmark tables.
  virtual std::string Description() const = 0;
  virtual RenderBackend backend() const = 0;
  // The GL function table loaded for this context.
  const GladGLContext& gl() const { return gl_; }

 protected:
  GladGLContext gl_{};
};

// Creates a context for `backend` (kAuto: the first of AvailableRenderBackends that works) and
// loads its function table. Throws nook::Error saying why when no context can be created.
std::unique_ptr<GlContext> CreateGlContext(RenderBackend backend);

// Per-platform factories (context_egl.cc, context_osmesa.cc); throw nook::Error with the reason.
std::unique_ptr<GlContext> CreateEglContext();
std::unique_ptr<GlContext> CreateOsmesaContext();

}  // namespace nook

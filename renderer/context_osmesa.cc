// OSMesa backend: Mesa's software rasterizer (llvmpipe) without any display or GPU.
#include <dlfcn.h>

#include <vector>

#include "core/error.h"
#include "renderer/gl_context.h"

namespace nook {
namespace {

// From GL/osmesa.h, which cannot be included here: it pulls in GL/gl.h, and glad's table must be
// the only GL declaration in this translation unit.
typedef struct osmesa_context* OSMesaContext;
typedef void (*OSMESAproc)();
constexpr int OSMESA_RGBA = GL_RGBA;
constexpr int OSMESA_FORMAT = 0x22;
constexpr int OSMESA_DEPTH_BITS = 0x30;
constexpr int OSMESA_PROFILE = 0x33;
constexpr int OSMESA_CORE_PROFILE = 0x34;
constexpr int OSMESA_CONTEXT_MAJOR_VERSION = 0x36;
constexpr int OSMESA_CONTEXT_MINOR_VERSION = 0x37;

using CreateContextAttribsFn = OSMesaContext (*)(const int*, OSMesaContext);
using MakeCurrentFn = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
using DestroyContextFn = void (*)(OSMesaContext);
using GetProcAddressFn = OSMESAproc (*)(const char*);

struct OsmesaLibrary {
  void* handle = nullptr;
  CreateContextAttribsFn create = nullptr;
  MakeCurrentFn make_current = nullptr;
  DestroyContextFn destroy = nullptr;
  GetProcAddressFn get_proc_address = nullptr;
};

// Loaded once, never closed (Mesa does not support being unloaded and reloaded).
const OsmesaLibrary& Library() {
  static const OsmesaLibrary library = [] {
    OsmesaLibrary lib;
    for (const char* name : {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}) {
      lib.handle = dlopen(name, RTLD_NOW | RTLD_LOCAL);
      if (lib.handle) break;
    }
    if (!lib.handle) return lib;
    lib.create = reinterpret_cast<CreateContextAttribsFn>(dlsym(lib.handle, "OSMesaCreateContextAttribs"));
    lib.make_current = reinterpret_cast<MakeCurrentFn>(dlsym(lib.handle, "OSMesaMakeCurrent"));
    lib.destroy = reinterpret_cast<DestroyContextFn>(dlsym(lib.handle, "OSMesaDestroyContext"));
    lib.get_proc_address = reinterpret_cast<GetProcAddressFn>(dlsym(lib.handle, "OSMesaGetProcAddress"));
    return lib;
  }();
  return library;
}

class OsmesaContext : public GlContext {
 public:
  OsmesaContext() {
    const OsmesaLibrary& lib = Library();
    if (!lib.handle) throw Error("libOSMesa not found (install libosmesa6)");
    if (!lib.create || !lib.make_current || !lib.destroy || !lib.get_proc_address) {
      throw Error("libOSMesa lacks OSMesaCreateContextAttribs (needs Mesa >= 12)");
    }
    const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                              OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    context_ = lib.create(attributes, nullptr);
    if (!context_) throw Error("OSMesaCreateContextAttribs failed for a 3.3 core profile");
    // OSMesa needs a colour buffer to become current; everything real renders to FBOs.
    buffer_.assign(16 * 16 * 4, 0);
    MakeCurrent();
    const int version = gladLoadGLContextUserPtr(
        &gl_, [](void* user, const char* name) -> GLADapiproc {
          return reinterpret_cast<GLADapiproc>(static_cast<const OsmesaLibrary*>(user)->get_proc_address(name));
        },
        const_cast<OsmesaLibrary*>(&lib));
    if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 33) {
      lib.destroy(context_);
      throw Error("OSMesa context is not OpenGL 3.3");
    }
    const char* renderer = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
    description_ = std::string("OSMesa ") + (renderer ? renderer : "?");
  }
  ~OsmesaContext() override { Library().destroy(context_); }

  void MakeCurrent() override {
    if (!Library().make_current(context_, buffer_.data(), GL_UNSIGNED_BYTE, 16, 16)) {
      throw Error("OSMesaMakeCurrent failed");
    }
  }
  std::string Description() const override { return description_; }
  RenderBackend backend() const override { return RenderBackend::kOsmesa; }

 private:
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
  std::string description_;
};

}  // namespace

std::unique_ptr<GlContext> CreateOsmesaContext() { return std::make_unique<OsmesaContext>(); }

}  // namespace nook

// EGL backend: the device platform (an NVIDIA GPU where there is one, else Mesa's software device)
// or Mesa's surfaceless platform; no display server needed. libEGL is dlopen'ed (RTLD_LOCAL).
#include <dlfcn.h>

#define EGL_NO_X11
#define MESA_EGL_NO_X11_HEADERS
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/logging.h"
#include "renderer/gl_context.h"

namespace nook {
namespace {

struct EglLibrary {
  void* handle = nullptr;
  PFNEGLGETPROCADDRESSPROC get_proc_address = nullptr;
  PFNEGLQUERYSTRINGPROC query_string = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLTERMINATEPROC terminate = nullptr;
  PFNEGLBINDAPIPROC bind_api = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config = nullptr;
  PFNEGLCREATECONTEXTPROC create_context = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context = nullptr;
  PFNEGLMAKECURRENTPROC make_current = nullptr;
  PFNEGLGETERRORPROC get_error = nullptr;
  PFNEGLQUERYDEVICESEXTPROC query_devices = nullptr;
  PFNEGLQUERYDEVICESTRINGEXTPROC query_device_string = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display = nullptr;
};

template <typename Fn>
void Resolve(const EglLibrary& lib, const char* name, Fn* fn) {
  *fn = reinterpret_cast<Fn>(dlsym(lib.handle, name));
  if (!*fn && lib.get_proc_address) *fn = reinterpret_cast<Fn>(lib.get_proc_address(name));
}

const EglLibrary& Library() {
  static const EglLibrary library = [] {
    EglLibrary lib;
    lib.handle = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!lib.handle) return lib;
    lib.get_proc_address = reinterpret_cast<PFNEGLGETPROCADDRESSPROC>(dlsym(lib.handle, "eglGetProcAddress"));
    Resolve(lib, "eglQueryString", &lib.query_string);
    Resolve(lib, "eglInitialize", &lib.initialize);
    Resolve(lib, "eglTerminate", &lib.terminate);
    Resolve(lib, "eglBindAPI", &lib.bind_api);
    Resolve(lib, "eglChooseConfig", &lib.choose_config);
    Resolve(lib, "eglCreateContext", &lib.create_context);
    Resolve(lib, "eglDestroyContext", &lib.destroy_context);
    Resolve(lib, "eglMakeCurrent", &lib.make_current);
    Resolve(lib, "eglGetError", &lib.get_error);
    Resolve(lib, "eglQueryDevicesEXT", &lib.query_devices);
    Resolve(lib, "eglQueryDeviceStringEXT", &lib.query_device_string);
    Resolve(lib, "eglGetPlatformDisplayEXT", &lib.get_platform_display);
    return lib;
  }();
  return library;
}

bool HasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t length = std::strlen(name);
  for (const char* p = std::strstr(list, name); p; p = std::strstr(p + 1, name)) {
    if ((p == list || p[-1] == ' ') && (p[length] == ' ' || p[length] == '\0')) return true;
  }
  return false;
}

// Displays to try, best first: NVIDIA devices (EGL_NV_device_cuda), other devices, surfaceless.
std::vector<std::pair<EGLDisplay, std::string>> CandidateDisplays(const EglLibrary& lib) {
  std::vector<std::pair<EGLDisplay, std::string>> candidates;
  if (!lib.get_platform_display) return candidates;
  if (lib.query_devices && lib.query_device_string) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (lib.query_devices(16, devices, &count) && count > 0) {
      std::vector<std::pair<EGLDisplay, std::string>> nvidia, others;
      for (EGLint i = 0; i < count; ++i) {
        const char* extensions = lib.query_device_string(devices[i], EGL_EXTENSIONS);
        EGLDisplay display = lib.get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (display == EGL_NO_DISPLAY) continue;
        const bool is_nvidia = HasExtension(extensions, "EGL_NV_device_cuda");
        (is_nvidia ? nvidia : others).emplace_back(display, "EGL device " + std::to_string(i) +
                                                                (is_nvidia ? " (NVIDIA)" : ""));
      }
      candidates.insert(candidates.end(), nvidia.begin(), nvidia.end());
      candidates.insert(candidates.end(), others.begin(), others.end());
    }
  }
  EGLDisplay surfaceless = lib.get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (surfaceless != EGL_NO_DISPLAY) candidates.emplace_back(surfaceless, "EGL surfaceless");
  return candidates;
}

class EglContext : public GlContext {
 public:
  EglContext() {
    const EglLibrary& lib = Library();
    if (!lib.handle) throw Error("libEGL.so.1 not found (install libegl1 and libegl-mesa0)");
    if (!lib.initialize || !lib.create_context || !lib.make_current) throw Error("libEGL is incomplete");
    if (!lib.get_platform_display) throw Error("EGL lacks eglGetPlatformDisplayEXT");
    std::string reasons;
    for (const auto& [display, name] : CandidateDisplays(lib)) {
      if (TryDisplay(lib, display)) {
        description_ = name;
        break;
      }
      reasons += name + " failed (EGL error 0x" + Hex(lib.get_error ? lib.get_error() : 0) + "); ";
    }
    if (context_ == EGL_NO_CONTEXT) throw Error("no EGL display gives an OpenGL 3.3 core context: " + reasons);
    const int version = gladLoadGLContextUserPtr(
        &gl_, [](void* user, const char* name) -> GLADapiproc {
          return reinterpret_cast<GLADapiproc>(static_cast<const EglLibrary*>(user)->get_proc_address(name));
        },
        const_cast<EglLibrary*>(&lib));
    if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 33) {
      throw Error("EGL context is not OpenGL 3.3");
    }
    const char* renderer = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
    description_ += std::string(" ") + (renderer ? renderer : "?");
  }

  ~EglContext() override {
    const EglLibrary& lib = Library();
    if (context_ != EGL_NO_CONTEXT) {
      lib.make_current(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      lib.destroy_context(display_, context_);
    }
    // The display is not terminated: displays are shared per device inside libEGL, and another
    // live context (or a later one) may be using it.
  }

  void MakeCurrent() override {
    if (!Library().make_current(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
      throw Error("eglMakeCurrent failed");
    }
  }
  std::string Description() const override { return description_; }
  RenderBackend backend() const override { return RenderBackend::kEgl; }

 private:
  static std::string Hex(EGLint value) {
    char buffer[16];
    std::snprintf(buffer, sizeof(buffer), "%x", value);
    return buffer;
  }

  bool TryDisplay(const EglLibrary& lib, EGLDisplay display) {
    EGLint major = 0, minor = 0;
    if (!lib.initialize(display, &major, &minor)) return false;
    if (!lib.bind_api(EGL_OPENGL_API)) return false;
    const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0,
                                        EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    // Surfaceless rendering needs no surface type; some drivers list configs only with PBUFFER.
    if (!lib.choose_config(display, config_attributes, &config, 1, &count) || count == 0) {
      const EGLint pbuffer_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE,
                                           EGL_PBUFFER_BIT, EGL_NONE};
      if (!lib.choose_config(display, pbuffer_attributes, &config, 1, &count) || count == 0) return false;
    }
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    EGLContext context = lib.create_context(display, config, EGL_NO_CONTEXT, context_attributes);
    if (context == EGL_NO_CONTEXT) return false;
    if (!lib.make_current(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      lib.destroy_context(display, context);
      return false;
    }
    display_ = display;
    context_ = context;
    return true;
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string description_;
};

}  // namespace

std::unique_ptr<GlContext> CreateEglContext() { return std::make_unique<EglContext>(); }

}  // namespace nook

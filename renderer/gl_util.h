// Internal GL helpers: shader programs, error checks, framebuffers (through a context's table).
#pragma once

#include <glad/gl.h>

#include <string>

namespace nook::gl_util {

// Compiles and links a program; throws nook::Error with the info log on failure.
GLuint CreateProgram(const GladGLContext& gl, const char* vertex_source, const char* fragment_source);

// Throws nook::Error "<what>: GL error 0x..." when glGetError reports one.
void CheckError(const GladGLContext& gl, const char* what);

// Off-screen targets of one image size: a (multisampled) sRGB colour target resolved into a plain
// one, and a single-sample attribute target (R32UI id + R32F depth + depth buffer).
struct Framebuffers {
  int width = 0, height = 0, samples = 0;
  GLuint color_fbo = 0, color_rbo = 0, color_depth_rbo = 0;  // multisampled when samples > 1
  GLuint resolve_fbo = 0, resolve_rbo = 0;
  GLuint attribute_fbo = 0, id_rbo = 0, zdepth_rbo = 0, attribute_depth_rbo = 0;

  void Create(const GladGLContext& gl, int width, int height, int samples);
  void Destroy(const GladGLContext& gl);
};

}  // namespace nook::gl_util

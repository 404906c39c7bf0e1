#include "renderer/gl_util.h"

#include <cstdio>
#include <vector>

#include "core/error.h"

namespace nook::gl_util {
namespace {

GLuint CompileShader(const GladGLContext& gl, GLenum type, const char* source) {
  const GLuint shader = gl.CreateShader(type);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    gl.GetShaderInfoLog(shader, sizeof(log), nullptr, log);
    gl.DeleteShader(shader);
    throw Error(std::string("shader compilation failed: ") + log);
  }
  return shader;
}

void CheckFramebuffer(const GladGLContext& gl, const char* what) {
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char buffer[96];
    std::snprintf(buffer, sizeof(buffer), "%s framebuffer incomplete (0x%x)", what, status);
    throw Error(buffer);
  }
}

GLuint Renderbuffer(const GladGLContext& gl, int samples, GLenum format, int width, int height) {
  GLuint rbo = 0;
  gl.GenRenderbuffers(1, &rbo);
  gl.BindRenderbuffer(GL_RENDERBUFFER, rbo);
  if (samples > 1) {
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, width, height);
  } else {
    gl.RenderbufferStorage(GL_RENDERBUFFER, format, width, height);
  }
  return rbo;
}

}  // namespace

void CheckError(const GladGLContext& gl, const char* what) {
  const GLenum error = gl.GetError();
  if (error != GL_NO_ERROR) {
    char buffer[128];
    std::snprintf(buffer, sizeof(buffer), "%s: GL error 0x%x", what, error);
    throw Error(buffer);
  }
}

GLuint CreateProgram(const GladGLContext& gl, const char* vertex_source, const char* fragment_source) {
  const GLuint vertex = CompileShader(gl, GL_VERTEX_SHADER, vertex_source);
  const GLuint fragment = CompileShader(gl, GL_FRAGMENT_SHADER, fragment_source);
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, vertex);
  gl.AttachShader(program, fragment);
  gl.LinkProgram(program);
  gl.DeleteShader(vertex);
  gl.DeleteShader(fragment);
  GLint ok = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    gl.GetProgramInfoLog(program, sizeof(log), nullptr, log);
    gl.DeleteProgram(program);
    throw Error(std::string("shader program link failed: ") + log);
  }
  return program;
}

void Framebuffers::Create(const GladGLContext& gl, int w, int h, int s) {
  width = w;
  height = h;
  samples = s;
  gl.GenFramebuffers(1, &color_fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, color_fbo);
  color_rbo = Renderbuffer(gl, samples, GL_SRGB8_ALPHA8, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rbo);
  color_depth_rbo = Renderbuffer(gl, samples, GL_DEPTH_COMPONENT32F, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, color_depth_rbo);
  CheckFramebuffer(gl, "colour");

  if (samples > 1) {
    gl.GenFramebuffers(1, &resolve_fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
    resolve_rbo = Renderbuffer(gl, 1, GL_SRGB8_ALPHA8, w, h);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_rbo);
    CheckFramebuffer(gl, "resolve");
  }

  gl.GenFramebuffers(1, &attribute_fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, attribute_fbo);
  id_rbo = Renderbuffer(gl, 1, GL_R32UI, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, id_rbo);
  zdepth_rbo = Renderbuffer(gl, 1, GL_R32F, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, zdepth_rbo);
  attribute_depth_rbo = Renderbuffer(gl, 1, GL_DEPTH_COMPONENT32F, w, h);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, attribute_depth_rbo);
  const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  gl.DrawBuffers(2, buffers);
  CheckFramebuffer(gl, "attribute");
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  CheckError(gl, "creating framebuffers");
}

void Framebuffers::Destroy(const GladGLContext& gl) {
  const GLuint fbos[] = {color_fbo, resolve_fbo, attribute_fbo};
  const GLuint rbos[] = {color_rbo, color_depth_rbo, resolve_rbo, id_rbo, zdepth_rbo, attribute_depth_rbo};
  for (GLuint fbo : fbos) if (fbo) gl.DeleteFramebuffers(1, &fbo);
  for (GLuint rbo : rbos) if (rbo) gl.DeleteRenderbuffers(1, &rbo);
  *this = Framebuffers();
}

}  // namespace nook::gl_util

#include "gl_program.h"

#include <algorithm>
#include <vector>

namespace aspect::gpu {
namespace {

Expected<GLuint> compile(GLenum type, const std::string& source, const char* name) {
  GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok) return shader;
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(std::max(length, 1), '\0');
  glGetShaderInfoLog(shader, length, nullptr, log.data());
  glDeleteShader(shader);
  return Error{std::string("OpenGL: shader ") + name + " does not compile: " + log.c_str()};
}

}  // namespace

Expected<GLuint> linkProgram(const std::string& vertex, const std::string& fragment,
                             const char* name, const std::function<void(GLuint)>& beforeLink) {
  auto vs = compile(GL_VERTEX_SHADER, vertex, name);
  if (!vs) return vs.error();
  auto fs = compile(GL_FRAGMENT_SHADER, fragment, name);
  if (!fs) {
    glDeleteShader(*vs);
    return fs.error();
  }
  GLuint program = glCreateProgram();
  glAttachShader(program, *vs);
  glAttachShader(program, *fs);
  if (beforeLink) beforeLink(program);
  glLinkProgram(program);
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(std::max(length, 1), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    glDeleteProgram(program);
    return Error{std::string("OpenGL: program ") + name + " does not link: " + log.c_str()};
  }
  return program;
}

Expected<io::ImageRGBA> readBack(GLuint framebuffer, int W, int H, int ss, int width, int height) {
  std::vector<float> pixels(size_t(W) * H * 4);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, pixels.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"OpenGL: drawing failed (GL error " + std::to_string(e) + ")"};
  // GL's rows start at the bottom.
  io::ImageRGBA image(width, height);
  const float share = 1.0f / float(ss * ss);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float* p = pixels.data() + (size_t(H - 1 - y) * W + x) * 4;
      float* o = image.at(x / ss, y / ss);
      for (int c = 0; c < 3; ++c) o[c] += p[c] * p[3] * share;
      o[3] += p[3] * share;
    }
  for (size_t i = 0; i < image.pixels.size(); i += 4) {
    const float a = image.pixels[i + 3];
    for (int c = 0; c < 3; ++c) image.pixels[i + c] = a > 0 ? image.pixels[i + c] / a : 0.0f;
    image.pixels[i + 3] = std::min(a, 1.0f);
  }
  return image;
}

GLuint makeTexture(GLenum target, GLint filter) {
  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(target, texture);
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return texture;
}

}  // namespace aspect::gpu

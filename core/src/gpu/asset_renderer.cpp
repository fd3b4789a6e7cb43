#include "aspect/gpu/asset_renderer.h"

#include <algorithm>

#include "aspect/gpu/surface_renderer.h"
#include "aspect/shaders/shader_sources.h"
#include "gl_program.h"

namespace aspect::gpu {
namespace {

enum Unit : int { kChartTable = 0, kCellFrames, kBaseColour, kPages };
constexpr int kTableWidth = 4096;  // texels per row of the chart and cell tables

// A table of RGBA float texels (8 floats an entry: two texels), kTableWidth wide.
void uploadTable(GLuint texture, std::vector<float> texels) {
  const size_t count = std::max<size_t>(texels.size() / 4, 1);
  const int rows = int((count + kTableWidth - 1) / kTableWidth);
  texels.resize(size_t(rows) * kTableWidth * 4, 0.0f);
  glBindTexture(GL_TEXTURE_2D, texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kTableWidth, rows, 0, GL_RGBA, GL_FLOAT,
               texels.data());
}

}  // namespace

struct AssetRenderer::Gl {
  GLuint viewDependent = 0, baseColour = 0;
  GLuint vao = 0, ibo = 0;
  GLuint buffers[6] = {};
  GLsizei indices = 0;
  GLuint chartTable = 0, cellFrames = 0, fallback = 0, pages = 0;
  GLuint fbo = 0, colour = 0, depth = 0;
  int width = 0, height = 0;
  Vec3 translation = Vec3::Zero();
  Bounds3 bounds;
  float colorScale = 1.0f;
  Vec3f hole = Vec3f::Zero();

  ~Gl() {
    for (GLuint p : {viewDependent, baseColour})
      if (p) glDeleteProgram(p);
    glDeleteBuffers(6, buffers);
    glDeleteBuffers(1, &ibo);
    glDeleteVertexArrays(1, &vao);
    const GLuint textures[] = {chartTable, cellFrames, fallback, pages, colour};
    glDeleteTextures(5, textures);
    glDeleteRenderbuffers(1, &depth);
    glDeleteFramebuffers(1, &fbo);
  }
};

AssetRenderer::~AssetRenderer() = default;

Expected<std::unique_ptr<AssetRenderer>> AssetRenderer::create(const asset::ImportedAsset& a) {
  if (epoxy_gl_version() < 33) return Error{"OpenGL: version 3.3 core is needed"};
  while (glGetError() != GL_NO_ERROR) {
  }  // errors of earlier calls are not this one's
  std::unique_ptr<AssetRenderer> r(new AssetRenderer);
  r->gl_ = std::make_unique<Gl>();
  Gl& gl = *r->gl_;
  gl.translation = a.translation;
  gl.colorScale = a.colorScale;
  gl.hole = a.holeColour.cast<float>();
  for (size_t i = 0; i < a.vertexCount(); ++i)
    gl.bounds.add(Vec3(a.positions[i * 3], a.positions[i * 3 + 1], a.positions[i * 3 + 2]));

  // The extension's attribute names are the shader's inputs (asset.vert), bound in this order.
  const char* inputs[] = {"position", "grid01", "grid23", "chartWeights", "chartIds"};
  auto viewDependent = linkProgram(a.vertexShader, a.fragmentShader, "of the asset", [&](GLuint p) {
    for (GLuint i = 0; i < 5; ++i) glBindAttribLocation(p, i, inputs[i]);
  });
  if (!viewDependent) return viewDependent.error();
  gl.viewDependent = *viewDependent;
  const std::string header = "#version 330 core\n";
  auto baseColour =
      linkProgram(header + std::string(shaders::shaderSource("base_colour.vert")),
                  header + std::string(shaders::shaderSource("base_colour.frag")), "base_colour",
                  [](GLuint p) { glBindFragDataLocation(p, 0, "colour"); });
  if (!baseColour) return baseColour.error();
  gl.baseColour = *baseColour;

  glGenVertexArrays(1, &gl.vao);
  glBindVertexArray(gl.vao);
  glGenBuffers(6, gl.buffers);
  const std::vector<float>* attributes[] = {&a.positions,    &a.grid01,   &a.grid23,
                                            &a.chartWeights, &a.chartIds, &a.uv};
  const int widths[] = {3, 4, 4, 4, 4, 2};
  for (GLuint i = 0; i < 6; ++i) {
    glBindBuffer(GL_ARRAY_BUFFER, gl.buffers[i]);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(attributes[i]->size() * sizeof(float)),
                 attributes[i]->data(), GL_STATIC_DRAW);
  }
  glGenBuffers(1, &gl.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gl.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(a.indices.size() * sizeof(uint32_t)),
               a.indices.data(), GL_STATIC_DRAW);
  gl.indices = GLsizei(a.indices.size());
  // Attribute i reads buffer i, except the base colour program's uv (location 1): buffer 5,
  // bound when that program draws.
  for (GLuint i = 0; i < 5; ++i) {
    glBindBuffer(GL_ARRAY_BUFFER, gl.buffers[i]);
    glEnableVertexAttribArray(i);
    glVertexAttribPointer(i, widths[i], GL_FLOAT, GL_FALSE, 0, nullptr);
  }
  glBindVertexArray(0);

  GLint maxSize = 0, maxLayers = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &maxLayers);
  if (a.layerWidth > maxSize || a.layerHeight > maxSize || int(a.pages.size()) > maxLayers ||
      a.fallback.width > maxSize || a.fallback.height > maxSize)
    return Error{"OpenGL: the asset's textures exceed this GL's (" + std::to_string(maxSize) +
                 " pixels, " + std::to_string(maxLayers) + " layers)"};
  glActiveTexture(GL_TEXTURE0 + kPages);
  gl.pages = makeTexture(GL_TEXTURE_2D_ARRAY, GL_LINEAR);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGBA16F, a.layerWidth, a.layerHeight,
               GLsizei(a.pages.size()), 0, GL_RGBA, GL_FLOAT, nullptr);
  for (size_t p = 0; p < a.pages.size(); ++p)
    glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, GLint(p), a.pages[p].width, a.pages[p].height, 1,
                    GL_RGBA, GL_FLOAT, a.pages[p].pixels.data());
  glActiveTexture(GL_TEXTURE0 + kBaseColour);
  gl.fallback = makeTexture(GL_TEXTURE_2D, GL_LINEAR);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, a.fallback.width, a.fallback.height, 0, GL_RGBA,
               GL_FLOAT, a.fallback.pixels.data());
  glActiveTexture(GL_TEXTURE0 + kChartTable);
  gl.chartTable = makeTexture(GL_TEXTURE_2D, GL_NEAREST);
  uploadTable(gl.chartTable, a.chartTable);
  glActiveTexture(GL_TEXTURE0 + kCellFrames);
  gl.cellFrames = makeTexture(GL_TEXTURE_2D, GL_NEAREST);
  uploadTable(gl.cellFrames, a.cellTable);
  glActiveTexture(GL_TEXTURE0);

  glGenFramebuffers(1, &gl.fbo);
  glGenRenderbuffers(1, &gl.depth);
  gl.colour = makeTexture(GL_TEXTURE_2D, GL_NEAREST);
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"OpenGL: uploading the asset failed (GL error " + std::to_string(e) + ")"};
  return r;
}

Expected<io::ImageRGBA> AssetRenderer::render(const camera::Camera& camera, AssetLook look,
                                              int supersampling) {
  Gl& gl = *gl_;
  GLint maxSize = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  const int ss = std::clamp(supersampling, 1,
                            std::max(1, int(maxSize) / std::max(camera.width(), camera.height())));
  const camera::Camera fine =
      ss == 1 ? camera : camera.resized(camera.width() * ss, camera.height() * ss);
  const int W = fine.width(), H = fine.height();
  if (W != gl.width || H != gl.height) {
    glBindTexture(GL_TEXTURE_2D, gl.colour);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, W, H, 0, GL_RGBA, GL_FLOAT, nullptr);
    glBindRenderbuffer(GL_RENDERBUFFER, gl.depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, W, H);
    glBindFramebuffer(GL_FRAMEBUFFER, gl.fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, gl.colour, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, gl.depth);
    gl.width = W;
    gl.height = H;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, gl.fbo);
  glViewport(0, 0, W, H);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);

  const Eigen::Matrix4f clip = SurfaceRenderer::clipFromLocal(fine, gl.translation, gl.bounds);
  const bool viewDependent = look == AssetLook::ViewDependent;
  const GLuint program = viewDependent ? gl.viewDependent : gl.baseColour;
  glUseProgram(program);
  auto uniform = [&](const char* name) { return glGetUniformLocation(program, name); };
  glUniformMatrix4fv(uniform("clipFromModel"), 1, GL_FALSE, clip.data());
  glBindVertexArray(gl.vao);
  if (viewDependent) {
    const Vec3f eye = (fine.position() - gl.translation).cast<float>();
    glUniform3fv(uniform("eyeModel"), 1, eye.data());
    glUniform1f(uniform("colorScale"), gl.colorScale);
    glUniform3fv(uniform("holeColor"), 1, gl.hole.data());
    glUniform1i(uniform("encodeSrgb"), 0);
    glUniform1i(uniform("pages"), kPages);
    glUniform1i(uniform("chartTable"), kChartTable);
    glUniform1i(uniform("cellFrames"), kCellFrames);
    glBindBuffer(GL_ARRAY_BUFFER, gl.buffers[1]);
  } else {
    glUniform1i(uniform("baseColour"), kBaseColour);
    glBindBuffer(GL_ARRAY_BUFFER, gl.buffers[5]);
  }
  glVertexAttribPointer(1, viewDependent ? 4 : 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  const GLenum targets[] = {GL_TEXTURE_2D, GL_TEXTURE_2D, GL_TEXTURE_2D, GL_TEXTURE_2D_ARRAY};
  const GLuint textures[] = {gl.chartTable, gl.cellFrames, gl.fallback, gl.pages};
  for (int unit = 0; unit < 4; ++unit) {
    glActiveTexture(GL_TEXTURE0 + unit);
    glBindTexture(targets[unit], textures[unit]);
  }
  glDrawElements(GL_TRIANGLES, gl.indices, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
  glUseProgram(0);
  glActiveTexture(GL_TEXTURE0);
  return readBack(gl.fbo, W, H, ss, camera.width(), camera.height());
}

}  // namespace aspect::gpu

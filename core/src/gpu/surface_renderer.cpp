#include "aspect/gpu/surface_renderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "aspect/shaders/shader_sources.h"
#include "gl_program.h"

namespace aspect::gpu {
namespace {

// Texture units, fixed for every program.
enum Unit : int { kChartTable = 0, kCellFrames, kSlice, kPages };
constexpr int kChartTableWidth = 1024;  // texels per row of the chart table
constexpr int kCellFramesWidth = 4096;

std::string glslHeader() {
  return "#version 330 core\n";
}

Expected<GLuint> link(const std::string& vertex, const std::string& fragment, const char* name) {
  auto program =
      linkProgram(vertex, fragment, name, [](GLuint p) { glBindFragDataLocation(p, 0, "colour"); });
  if (!program) return program;
  glUseProgram(*program);
  auto bindUnit = [&](const char* sampler, int unit) {
    const GLint at = glGetUniformLocation(*program, sampler);
    if (at >= 0) glUniform1i(at, unit);
  };
  bindUnit("chartTable", kChartTable);
  bindUnit("cellFrames", kCellFrames);
  bindUnit("slice", kSlice);
  bindUnit("pages", kPages);
  return program;
}

}  // namespace

struct SurfaceRenderer::Gl {
  struct Overlay {
    GLuint vao = 0, vbo = 0;
    GLsizei vertices = 0;
    OverlayPrimitive primitive = OverlayPrimitive::Lines;
    OverlayStyle style;
  };
  // A mesh's triangles as uploaded; the slice's texture coordinates go in sliceVbo.
  struct Geometry {
    GLuint vao = 0, vbo = 0, ibo = 0, sliceVbo = 0;
    GLsizei indices = 0;
    std::vector<drawable::ChartVertex> vertices;  // for the slice's texture coordinates
  };
  GLuint sliceProgram = 0, fullProgram = 0, overlayProgram = 0;
  Overlay overlays[kOverlaySlots];
  Geometry geometry[2];  // the mesh, and the coarse one (if any)
  GLuint chartTable = 0, cellFrames = 0, slice = 0, pages = 0;
  std::vector<float> chartTableTexels;  // 3 RGBA texels per chart, see chart_table.glsl
  int sliceWidth = 0, sliceHeight = 0;
  // The offscreen target of render() and drawOffscreen().
  GLuint outputFbo = 0, output = 0, outputDepth = 0;
  int outputWidth = 0, outputHeight = 0;

  ~Gl() {
    for (GLuint p : {sliceProgram, fullProgram, overlayProgram})
      if (p) glDeleteProgram(p);
    for (Overlay& o : overlays) {
      glDeleteBuffers(1, &o.vbo);
      glDeleteVertexArrays(1, &o.vao);
    }
    for (Geometry& g : geometry) {
      const GLuint buffers[] = {g.vbo, g.ibo, g.sliceVbo};
      glDeleteBuffers(3, buffers);
      glDeleteVertexArrays(1, &g.vao);
    }
    const GLuint textures[] = {chartTable, cellFrames, slice, pages, output};
    glDeleteTextures(5, textures);
    glDeleteRenderbuffers(1, &outputDepth);
    glDeleteFramebuffers(1, &outputFbo);
  }

  void upload(Geometry& g, const drawable::ChartMesh& mesh, const Vec3f& shift) {
    g.vertices = mesh.vertices();
    for (drawable::ChartVertex& v : g.vertices)
      for (int c = 0; c < 3; ++c) v.position[c] += shift[c];
    const auto& v = g.vertices;
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &g.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(drawable::ChartVertex)), v.data(),
                 GL_STATIC_DRAW);
    using V = drawable::ChartVertex;
    const GLsizei stride = sizeof(V);
    auto at = [](size_t offset) { return reinterpret_cast<const void*>(offset); };
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(V, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(V, grid)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride,
                          at(offsetof(V, grid) + 4 * sizeof(float)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(V, weight)));
    glEnableVertexAttribArray(4);
    glVertexAttribIPointer(4, 4, GL_INT, stride, at(offsetof(V, chart)));
    glGenBuffers(1, &g.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.indices().size() * sizeof(uint32_t)),
                 mesh.indices().data(), GL_STATIC_DRAW);
    g.indices = GLsizei(mesh.indices().size());
    // The slice's texture coordinates come with the slice (uploadSlice); until then, none.
    glGenBuffers(1, &g.sliceVbo);
    glVertexAttrib4f(5, -1.0f, -1.0f, -1.0f, -1.0f);
    glVertexAttrib4f(6, -1.0f, -1.0f, -1.0f, -1.0f);
    glBindVertexArray(0);
  }

  void uploadChartTable() {
    const int texels = int(chartTableTexels.size() / 4);
    const int rows = std::max(1, (texels + kChartTableWidth - 1) / kChartTableWidth);
    chartTableTexels.resize(size_t(rows) * kChartTableWidth * 4, 0.0f);
    glActiveTexture(GL_TEXTURE0 + kChartTable);
    glBindTexture(GL_TEXTURE_2D, chartTable);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kChartTableWidth, rows, 0, GL_RGBA, GL_FLOAT,
                 chartTableTexels.data());
  }

  float* chartTexel(int chart, int k) {
    const size_t at = (size_t(chart) * 3 + k) * 4;
    if (chartTableTexels.size() < at + 4) chartTableTexels.resize(at + 4, 0.0f);
    return chartTableTexels.data() + at;
  }

  void resizeOutput(int width, int height) {
    if (width == outputWidth && height == outputHeight) return;
    glBindTexture(GL_TEXTURE_2D, output);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, width, height, 0, GL_RGBA, GL_FLOAT, nullptr);
    glBindRenderbuffer(GL_RENDERBUFFER, outputDepth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, outputFbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, output, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, outputDepth);
    outputWidth = width;
    outputHeight = height;
  }
};

Expected<std::unique_ptr<SurfaceRenderer>> SurfaceRenderer::create(
    const drawable::ChartMesh& mesh, const drawable::ChartMesh* coarse) {
  if (epoxy_gl_version() < 33)
    return Error{"OpenGL: version 3.3 core is needed, the context has " +
                 std::to_string(epoxy_gl_version() / 10) + "." +
                 std::to_string(epoxy_gl_version() % 10)};
  std::unique_ptr<SurfaceRenderer> r(new SurfaceRenderer);
  r->gl_ = std::make_unique<Gl>();
  Gl& gl = *r->gl_;
  r->origin_ = mesh.origin();
  r->localBounds_ = mesh.localBounds();

  auto source = [](const char* name) { return std::string(shaders::shaderSource(name)); };
  const std::string header = glslHeader();
  const std::string vertex = header + source("surface.vert");
  const std::string common = header + source("chart_table.glsl");
  auto slice = link(vertex, common + source("slice.frag"), "slice");
  if (!slice) return slice.error();
  gl.sliceProgram = *slice;
  auto full = link(vertex, common + source("full.frag"), "full");
  if (!full) return full.error();
  gl.fullProgram = *full;
  auto overlay = link(header + source("overlay.vert"), header + source("overlay.frag"), "overlay");
  if (!overlay) return overlay.error();
  gl.overlayProgram = *overlay;

  gl.upload(gl.geometry[0], mesh, Vec3f::Zero());
  // The coarse mesh's positions relative to the mesh's origin, as every draw's matrix expects.
  if (coarse) gl.upload(gl.geometry[1], *coarse, (coarse->origin() - mesh.origin()).cast<float>());

  gl.chartTable = makeTexture(GL_TEXTURE_2D, GL_NEAREST);
  gl.cellFrames = makeTexture(GL_TEXTURE_2D, GL_NEAREST);
  gl.slice = makeTexture(GL_TEXTURE_2D, GL_LINEAR);
  gl.pages = makeTexture(GL_TEXTURE_2D_ARRAY, GL_LINEAR);
  gl.output = makeTexture(GL_TEXTURE_2D, GL_NEAREST);
  glGenRenderbuffers(1, &gl.outputDepth);
  glGenFramebuffers(1, &gl.outputFbo);
  gl.uploadChartTable();
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"OpenGL: setting up the surface failed (GL error " + std::to_string(e) + ")"};
  return r;
}

SurfaceRenderer::~SurfaceRenderer() = default;

void SurfaceRenderer::uploadSlice(const drawable::EyeSlice& slice, const std::vector<int>& charts,
                                  bool wholeAsked) {
  Gl& gl = *gl_;
  // A host (a QOpenGLWidget's QPainter) may leave unpack state behind: a pixel buffer bound
  // would make the uploads read from it.
  glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
  glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
  glActiveTexture(GL_TEXTURE0 + kSlice);
  glBindTexture(GL_TEXTURE_2D, gl.slice);
  const bool whole = wholeAsked || !hasSlice_ || gl.sliceWidth != slice.atlasWidth() ||
                     gl.sliceHeight != slice.atlasHeight();
  if (whole) {
    // Half floats keep 11 bits of mantissa (~66 dB), plenty for a picture, at half the memory.
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, slice.atlasWidth(), slice.atlasHeight(), 0, GL_RGBA,
                 GL_FLOAT, slice.texels().data());
    gl.sliceWidth = slice.atlasWidth();
    gl.sliceHeight = slice.atlasHeight();
    // Every corner's texture coordinate in each of its charts' tiles: texel i of a tile of size T
    // lies at grid (i + 1/2) / T.
    const float sx = 1.0f / float(slice.atlasWidth()), sy = 1.0f / float(slice.atlasHeight());
    for (Gl::Geometry& g : gl.geometry) {
      if (!g.vao) continue;
      std::vector<float> uv(g.vertices.size() * 8, -1.0f);
      for (size_t i = 0; i < g.vertices.size(); ++i) {
        const drawable::ChartVertex& v = g.vertices[i];
        for (int k = 0; k < drawable::kChartsPerVertex; ++k) {
          if (v.chart[k] < 0 || v.chart[k] >= slice.chartCount()) continue;
          const drawable::SliceTile& t = slice.tile(v.chart[k]);
          if (t.size == 0) continue;
          uv[i * 8 + 2 * k] = (float(t.x) + v.grid[k][0] * float(t.size)) * sx;
          uv[i * 8 + 2 * k + 1] = (float(t.y) + v.grid[k][1] * float(t.size)) * sy;
        }
      }
      glBindVertexArray(g.vao);
      glBindBuffer(GL_ARRAY_BUFFER, g.sliceVbo);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(uv.size() * sizeof(float)), uv.data(),
                   GL_STATIC_DRAW);
      glEnableVertexAttribArray(5);
      glVertexAttribPointer(5, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float), nullptr);
      glEnableVertexAttribArray(6);
      glVertexAttribPointer(6, 4, GL_FLOAT, GL_FALSE, 8 * sizeof(float),
                            reinterpret_cast<const void*>(4 * sizeof(float)));
      glBindVertexArray(0);
    }
  } else {
    glPixelStorei(GL_UNPACK_ROW_LENGTH, slice.atlasWidth());
    for (int c : charts) {
      const drawable::SliceTile& t = slice.tile(c);
      if (t.size == 0) continue;
      // The tile with its gutter.
      const float* first =
          slice.texels().data() + (size_t(t.y - 1) * slice.atlasWidth() + t.x - 1) * 4;
      glTexSubImage2D(GL_TEXTURE_2D, 0, t.x - 1, t.y - 1, t.size + 2, t.size + 2, GL_RGBA, GL_FLOAT,
                      first);
    }
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  }
  hasSlice_ = true;
}

void SurfaceRenderer::setOverlay(int slot, OverlayPrimitive primitive,
                                 const std::vector<Vec3>& world, const OverlayStyle& style) {
  if (slot < 0 || slot >= kOverlaySlots) return;
  Gl::Overlay& o = gl_->overlays[slot];
  o.primitive = primitive;
  o.style = style;
  o.vertices = GLsizei(primitive == OverlayPrimitive::Lines ? world.size() / 2 * 2 : world.size());
  if (o.vertices == 0) return;
  // Relative to the mesh's origin in float, as the surface's own vertices are.
  std::vector<float> local(size_t(o.vertices) * 3);
  for (GLsizei i = 0; i < o.vertices; ++i)
    for (int c = 0; c < 3; ++c) local[size_t(i) * 3 + c] = float(world[size_t(i)][c] - origin_[c]);
  if (!o.vao) {
    glGenVertexArrays(1, &o.vao);
    glGenBuffers(1, &o.vbo);
  }
  glBindVertexArray(o.vao);
  glBindBuffer(GL_ARRAY_BUFFER, o.vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(local.size() * sizeof(float)), local.data(),
               GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  glBindVertexArray(0);
}

bool SurfaceRenderer::hasOverlay(int slot) const {
  return slot >= 0 && slot < kOverlaySlots && gl_->overlays[slot].vertices > 0;
}

Status SurfaceRenderer::uploadRepresentation(const compress::ImageRepresentation& rep) {
  Gl& gl = *gl_;
  int width = 1, height = 1;
  for (int p = 0; p < rep.pageCount(); ++p) {
    width = std::max(width, rep.pageWidth(p));
    height = std::max(height, rep.pageHeight(p));
  }
  GLint maxSize = 0, maxLayers = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &maxLayers);
  if (width > maxSize || height > maxSize || rep.pageCount() > maxLayers)
    return Error{"OpenGL: the image representation's pages (" + std::to_string(rep.pageCount()) +
                 " of " + std::to_string(width) + " x " + std::to_string(height) +
                 ") exceed this GL's textures (" + std::to_string(maxSize) + " pixels, " +
                 std::to_string(maxLayers) + " layers)"};
  glActiveTexture(GL_TEXTURE0 + kPages);
  glBindTexture(GL_TEXTURE_2D_ARRAY, gl.pages);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGB16F, width, height, std::max(rep.pageCount(), 1), 0,
               GL_RGB, GL_FLOAT, nullptr);
  for (int p = 0; p < rep.pageCount(); ++p)
    glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, p, rep.pageWidth(p), rep.pageHeight(p), 1, GL_RGB,
                    GL_FLOAT, rep.page(p).data());

  // Cell frames, two texels a cell, charts in order.
  std::vector<float> frames;
  std::vector<int> firstCell(rep.chartCount(), 0);
  for (int c = 0; c < rep.chartCount(); ++c) {
    firstCell[c] = int(frames.size() / 8);
    const int n = rep.chart(c).cells;
    for (int cy = 0; cy < n; ++cy)
      for (int cx = 0; cx < n; ++cx) {
        const manifold::Frame& f = rep.cellFrame(c, cx, cy);
        const float cell[8] = {
            float(f.T.x()), float(f.T.y()), float(f.T.z()), rep.cellEmpty(c, cx, cy) ? 1.0f : 0.0f,
            float(f.N.x()), float(f.N.y()), float(f.N.z()), 0.0f};
        frames.insert(frames.end(), cell, cell + 8);
      }
  }
  const int texels = int(frames.size() / 4);
  const int rows = std::max(1, (texels + kCellFramesWidth - 1) / kCellFramesWidth);
  if (rows > maxSize) return Error{"OpenGL: the image representation has too many cells"};
  frames.resize(size_t(rows) * kCellFramesWidth * 4, 0.0f);
  glActiveTexture(GL_TEXTURE0 + kCellFrames);
  glBindTexture(GL_TEXTURE_2D, gl.cellFrames);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kCellFramesWidth, rows, 0, GL_RGBA, GL_FLOAT,
               frames.data());

  for (int c = 0; c < rep.chartCount(); ++c) {
    const compress::ChartLayout& L = rep.chart(c);
    float* tile = gl.chartTexel(c, 1);
    tile[0] = float(L.x);
    tile[1] = float(L.y);
    tile[2] = float(L.page);
    tile[3] = float(L.cells);
    float* dims = gl.chartTexel(c, 2);
    dims[0] = float(L.directions);
    dims[1] = L.radius;
    dims[2] = float(firstCell[c]);
  }
  gl.uploadChartTable();
  hasRepresentation_ = true;
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    return Error{"OpenGL: uploading the image representation failed (GL error " +
                 std::to_string(e) + ")"};
  return {};
}

Eigen::Matrix4f SurfaceRenderer::clipFromLocal(const camera::Camera& camera, const Vec3& origin,
                                               const Bounds3& localBounds) {
  const Mat3& R = camera.cameraFromWorldRotation();
  const Vec3 t = R * origin + camera.cameraFromWorldTranslation();
  Eigen::Matrix4d cameraFromLocal = Eigen::Matrix4d::Identity();
  cameraFromLocal.topLeftCorner<3, 3>() = R;
  cameraFromLocal.topRightCorner<3, 1>() = t;
  // Depth range: the bounds' corners along the optical axis, with a margin.
  double zMin = std::numeric_limits<double>::infinity(), zMax = -zMin;
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner((k & 1) ? localBounds.max.x() : localBounds.min.x(),
                      (k & 2) ? localBounds.max.y() : localBounds.min.y(),
                      (k & 4) ? localBounds.max.z() : localBounds.min.z());
    const double z = (R * corner + t).z();
    zMin = std::min(zMin, z);
    zMax = std::max(zMax, z);
  }
  if (!std::isfinite(zMin)) zMin = 0.0, zMax = 1.0;
  const Mat3& K = camera.K();
  const double W = camera.width(), H = camera.height();
  Eigen::Matrix4d clipFromCamera = Eigen::Matrix4d::Zero();
  if (camera.orthographic()) {
    const double margin = 0.01 * (zMax - zMin) + 1e-9 * std::max(1.0, std::abs(zMax));
    const double n = zMin - margin, f = zMax + margin;
    clipFromCamera.row(0) << 2 * K(0, 0) / W, 2 * K(0, 1) / W, 0, 2 * K(0, 2) / W - 1;
    clipFromCamera.row(1) << 0, -2 * K(1, 1) / H, 0, 1 - 2 * K(1, 2) / H;
    clipFromCamera.row(2) << 0, 0, 2 / (f - n), -(f + n) / (f - n);
    clipFromCamera.row(3) << 0, 0, 0, 1;
  } else {
    double f = zMax > 0 ? zMax * 1.01 : 1.0;
    double n = std::max(zMin * 0.99, f * 1e-5);
    if (!(n < f)) n = f * 1e-5;
    clipFromCamera.row(0) << 2 * K(0, 0) / W, 2 * K(0, 1) / W, 2 * K(0, 2) / W - 1, 0;
    clipFromCamera.row(1) << 0, -2 * K(1, 1) / H, 1 - 2 * K(1, 2) / H, 0;
    clipFromCamera.row(2) << 0, 0, (f + n) / (f - n), -2 * f * n / (f - n);
    clipFromCamera.row(3) << 0, 0, 1, 0;
  }
  return (clipFromCamera * cameraFromLocal).cast<float>();
}

void SurfaceRenderer::draw(const camera::Camera& camera, Shading shading, unsigned target,
                           int width, int height, const DrawSettings& settings) {
  Gl& gl = *gl_;
  const Eigen::Matrix4f clip = clipFromLocal(camera, origin_, localBounds_);
  glBindFramebuffer(GL_FRAMEBUFFER, target);
  glViewport(0, 0, width, height);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  Vec3 background = settings.background;
  if (settings.encodeSrgb)
    for (int c = 0; c < 3; ++c) background[c] = io::linearToSrgb(float(background[c]));
  glClearColor(float(background.x()), float(background.y()), float(background.z()),
               settings.backgroundAlpha);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);

  const bool full = shading == Shading::Full;
  const GLuint program = full ? gl.fullProgram : gl.sliceProgram;
  glUseProgram(program);
  glUniformMatrix4fv(glGetUniformLocation(program, "clipFromLocal"), 1, GL_FALSE, clip.data());
  const Vec3f hole = settings.holeColour.cast<float>();
  glUniform3fv(glGetUniformLocation(program, "holeColour"), 1, hole.data());
  glUniform1i(glGetUniformLocation(program, "encodeSrgb"), settings.encodeSrgb ? 1 : 0);
  if (full) {
    const Vec3f eyeLocal = (camera.position() - origin_).cast<float>();
    const Vec3f towardEye = (-camera.forward()).normalized().cast<float>();
    glUniform3fv(glGetUniformLocation(program, "eyeLocal"), 1, eyeLocal.data());
    glUniform3fv(glGetUniformLocation(program, "towardEye"), 1, towardEye.data());
    glUniform1i(glGetUniformLocation(program, "orthographic"), camera.orthographic() ? 1 : 0);
  }
  glActiveTexture(GL_TEXTURE0 + kChartTable);
  glBindTexture(GL_TEXTURE_2D, gl.chartTable);
  glActiveTexture(GL_TEXTURE0 + kCellFrames);
  glBindTexture(GL_TEXTURE_2D, gl.cellFrames);
  glActiveTexture(GL_TEXTURE0 + kSlice);
  glBindTexture(GL_TEXTURE_2D, gl.slice);
  glActiveTexture(GL_TEXTURE0 + kPages);
  glBindTexture(GL_TEXTURE_2D_ARRAY, gl.pages);
  const Gl::Geometry& geometry =
      settings.coarse && gl.geometry[1].vao ? gl.geometry[1] : gl.geometry[0];
  glBindVertexArray(geometry.vao);
  glDrawElements(GL_TRIANGLES, geometry.indices, GL_UNSIGNED_INT, nullptr);
  drawOverlays(camera, clip, settings);
  // What a host drawing after us (QPainter over the editor's viewport) expects to find.
  glBindVertexArray(0);
  glUseProgram(0);
  glDisable(GL_DEPTH_TEST);
  for (GLenum unit : {kChartTable, kCellFrames, kSlice}) {
    glActiveTexture(GL_TEXTURE0 + unit);
    glBindTexture(GL_TEXTURE_2D, 0);
  }
  glActiveTexture(GL_TEXTURE0 + kPages);
  glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
  glActiveTexture(GL_TEXTURE0);
}

void SurfaceRenderer::drawOverlays(const camera::Camera& camera, const Eigen::Matrix4f& clip,
                                   const DrawSettings& settings) {
  Gl& gl = *gl_;
  bool any = false;
  for (const Gl::Overlay& o : gl.overlays) any = any || o.vertices > 0;
  if (!any) return;
  const GLuint program = gl.overlayProgram;
  glUseProgram(program);
  glUniformMatrix4fv(glGetUniformLocation(program, "clipFromLocal"), 1, GL_FALSE, clip.data());
  const Vec3f eyeLocal = (camera.position() - origin_).cast<float>();
  const Vec3f towardEye = (-camera.forward()).normalized().cast<float>();
  glUniform3fv(glGetUniformLocation(program, "eyeLocal"), 1, eyeLocal.data());
  glUniform3fv(glGetUniformLocation(program, "towardEye"), 1, towardEye.data());
  glUniform1i(glGetUniformLocation(program, "orthographic"), camera.orthographic() ? 1 : 0);
  const double size = localBounds_.empty() ? 1.0 : localBounds_.diagonal();
  glUniform1f(glGetUniformLocation(program, "nudge"), float(1e-3 * size));
  glEnable(GL_PROGRAM_POINT_SIZE);
  glEnable(GL_BLEND);
  // Straight alpha over the picture; the target's alpha (render()'s coverage) gains the lines'.
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  for (const Gl::Overlay& o : gl.overlays) {
    if (o.vertices == 0) continue;
    Vec3 c = o.style.colour;
    if (settings.encodeSrgb)
      for (int k = 0; k < 3; ++k) c[k] = io::linearToSrgb(float(c[k]));
    const bool points = o.primitive == OverlayPrimitive::Points;
    glUniform1f(glGetUniformLocation(program, "pointSize"), o.style.pointSize);
    glUniform1i(glGetUniformLocation(program, "roundPoints"), points ? 1 : 0);
    glBindVertexArray(o.vao);
    // The hidden parts first (where the surface is nearer), then the visible ones over them.
    for (const bool hidden : {true, false}) {
      const float alpha = hidden ? o.style.hiddenOpacity : o.style.opacity;
      if (alpha <= 0.0f) continue;
      glDepthFunc(hidden ? GL_GREATER : GL_LEQUAL);
      glUniform4f(glGetUniformLocation(program, "overlayColour"), float(c.x()), float(c.y()),
                  float(c.z()), std::min(alpha, 1.0f));
      glDrawArrays(points ? GL_POINTS : GL_LINES, 0, o.vertices);
    }
  }
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glDisable(GL_PROGRAM_POINT_SIZE);
}

void SurfaceRenderer::drawOffscreen(const camera::Camera& camera, Shading shading,
                                    const DrawSettings& settings) {
  gl_->resizeOutput(camera.width(), camera.height());
  draw(camera, shading, gl_->outputFbo, camera.width(), camera.height(), settings);
}

void SurfaceRenderer::finish() {
  glFinish();
}

Expected<io::ImageRGBA> SurfaceRenderer::render(const camera::Camera& camera, Shading shading,
                                                int supersampling, const DrawSettings& settings) {
  Gl& gl = *gl_;
  GLint maxSize = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  const int ss = std::clamp(supersampling, 1,
                            std::max(1, int(maxSize) / std::max(camera.width(), camera.height())));
  const camera::Camera fine =
      ss == 1 ? camera : camera.resized(camera.width() * ss, camera.height() * ss);
  const int W = fine.width(), H = fine.height();
  gl.resizeOutput(W, H);
  DrawSettings linear = settings;
  linear.encodeSrgb = false;
  draw(fine, shading, gl.outputFbo, W, H, linear);
  return readBack(gl.outputFbo, W, H, ss, camera.width(), camera.height());
}

}  // namespace aspect::gpu

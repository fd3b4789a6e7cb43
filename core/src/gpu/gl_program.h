#pragma once
// What the gpu module's renderers share (internal): compiling and linking a program, with the
// driver's log in the error, and reading an offscreen target back as render:: draws pictures.

#include <epoxy/gl.h>

#include <functional>
#include <string>

#include "aspect/io/image_io.h"
#include "aspect/util/expected.h"

namespace aspect::gpu {

// `beforeLink` binds attribute and output locations.
Expected<GLuint> linkProgram(const std::string& vertex, const std::string& fragment,
                             const char* name,
                             const std::function<void(GLuint program)>& beforeLink = {});

// The framebuffer's W x H float RGBA, drawn at `ss` times the picture's size along each axis,
// as a width x height picture: each pixel the mean of its subpixels, premultiplied by their
// coverage (alpha) and divided by it again, as render::castSupersampled does.
Expected<io::ImageRGBA> readBack(GLuint framebuffer, int W, int H, int ss, int width, int height);

GLuint makeTexture(GLenum target, GLint filter);

}  // namespace aspect::gpu

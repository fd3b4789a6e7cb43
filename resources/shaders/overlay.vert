// Lines and points over the surface (gpu::SurfaceRenderer::setOverlay), in the same local
// coordinates as surface.vert, moved toward the eye by `nudge` so that what lies on the surface
// is not buried in it by the depth test.
uniform mat4 clipFromLocal;
uniform vec3 eyeLocal;
uniform vec3 towardEye;  // for orthographic cameras
uniform bool orthographic;
uniform float nudge;
uniform float pointSize;

layout(location = 0) in vec3 position;

void main() {
  vec3 toEye = orthographic ? towardEye : normalize(eyeLocal - position);
  gl_Position = clipFromLocal * vec4(position + nudge * toEye, 1.0);
  gl_PointSize = pointSize;
}

#version 300 es
// The vertex shader of an exported asset (the ASPECT_view_dependent_texture glTF extension,
// README "Exported assets"): GLSL ES 3.00, for WebGL 2 and any GL 3.3+ that takes ES shaders.
// Every corner carries the grid coordinates and weights of the (up to four) charts covering its
// triangle; positions are the mesh's own (its node places it in the scene).
uniform mat4 clipFromModel;

in vec3 position;
in vec4 grid01;        // charts 0 and 1: (s, t) on each chart's cell grid, [0, 1]^2
in vec4 grid23;        // charts 2 and 3
in vec4 chartWeights;  // each chart's blend weight
in vec4 chartIds;      // chart indices; -1: no chart in that slot

out vec3 modelPosition;
out vec4 chartGrid01;
out vec4 chartGrid23;
out vec4 weights;
flat out ivec4 charts;

void main() {
  modelPosition = position;
  chartGrid01 = grid01;
  chartGrid23 = grid23;
  weights = chartWeights;
  charts = ivec4(floor(chartIds + 0.5));
  gl_Position = clipFromModel * vec4(position, 1.0);
}

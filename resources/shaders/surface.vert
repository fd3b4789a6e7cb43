// The surface, in coordinates relative to the mesh's centre (drawable::ChartMesh): every corner
// carries the grid coordinates and weights of the (up to four) charts covering its triangle.
uniform mat4 clipFromLocal;

layout(location = 0) in vec3 position;
layout(location = 1) in vec4 grid01;  // charts 0 and 1: (s, t) on each chart's grid
layout(location = 2) in vec4 grid23;  // charts 2 and 3
layout(location = 3) in vec4 weights;
layout(location = 4) in ivec4 charts;  // -1: no chart in that slot
// Where each chart's grid point is in the slice's atlas (normalised); x < 0: no texels.
layout(location = 5) in vec4 sliceUv01;
layout(location = 6) in vec4 sliceUv23;

out vec3 localPosition;
out vec4 chartGrid01;
out vec4 chartGrid23;
out vec4 chartWeights;
flat out ivec4 chartIds;
out vec4 sliceTexcoord01;
out vec4 sliceTexcoord23;

void main() {
  localPosition = position;
  chartGrid01 = grid01;
  chartGrid23 = grid23;
  chartWeights = weights;
  chartIds = charts;
  sliceTexcoord01 = sliceUv01;
  sliceTexcoord23 = sliceUv23;
  gl_Position = clipFromLocal * vec4(position, 1.0);
}

// The surface, in coordinates relative to the mesh's centre (drawable::ChartMesh). The plain
// triangles (depth pass) and the chart triangles share this shader, so both give the same depth.
uniform mat4 clipFromLocal;

layout(location = 0) in vec3 position;
layout(location = 1) in vec2 grid;
layout(location = 2) in float weight;
layout(location = 3) in int chart;

out vec3 localPosition;
out vec2 chartGrid;
out float chartWeight;
flat out int chartId;

invariant gl_Position;

void main() {
  localPosition = position;
  chartGrid = grid;
  chartWeight = weight;
  chartId = chart;
  gl_Position = clipFromLocal * vec4(position, 1.0);
}

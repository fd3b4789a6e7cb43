// What the slice and the full shader share: the per-chart and per-cell tables (RGBA float
// texels read with texelFetch), the vertex shader's outputs, and the final colour.
// Chart c has three texels at 3c, 3c + 1, 3c + 2:
//   slice tile (x, y, size, 0); image tile (x, y, page, cells n); (directions m, radius, first cell, 0).
// Cell k of the image representation has two texels at 2k, 2k + 1: (T, empty), (N, 0).
uniform sampler2D chartTable;
uniform sampler2D cellFrames;
uniform vec3 holeColour;  // surface no sample describes
uniform bool encodeSrgb;  // for 8-bit targets (a window); float targets stay linear

in vec3 localPosition;
in vec4 chartGrid01;
in vec4 chartGrid23;
in vec4 chartWeights;
flat in ivec4 chartIds;
in vec4 sliceTexcoord01;
in vec4 sliceTexcoord23;

out vec4 colour;

vec4 tableTexel(sampler2D table, int index) {
  int width = textureSize(table, 0).x;
  return texelFetch(table, ivec2(index % width, index / width), 0);
}

vec2 chartGrid(int k) {
  return k == 0 ? chartGrid01.xy : k == 1 ? chartGrid01.zw : k == 2 ? chartGrid23.xy : chartGrid23.zw;
}

vec3 srgbFromLinear(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// The charts' weighted sum (premultiplied by each chart's coverage in .a) divided by their
// weights: the partition of unity over the charts that have data here.
void writeColour(vec4 sum) {
  vec3 c = sum.a > 0.0 ? sum.rgb / sum.a : holeColour;
  colour = vec4(encodeSrgb ? srgbFromLinear(c) : c, 1.0);
}

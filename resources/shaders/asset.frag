#version 300 es
// The fragment shader of an exported asset: the image representation's 4D lookup per pixel
// (seed section 7.2), the same computation as full.frag and compress::ImageRepresentation. In
// each of the fragment's charts, the four cells around the point, each with its own local frame,
// give four stereographic direction coordinates, each one bilinear tap of that cell's m x m
// square of directions; the charts' colours are blended by their weights.
// Everything at full precision: the tables hold indices past half float's 65,504 (first cells),
// and GLSL ES samplers default to lowp, which drivers may evaluate in 16 bits (Mesa does).
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp sampler2DArray;

uniform sampler2DArray pages;  // page p in layer p, at the layer's top left (row 0 on top)
uniform sampler2D chartTable;  // RGBA float; chart c: texel 2c (x, y, page, cells n),
                               // texel 2c + 1 (directions m, radius, first cell, 0)
uniform sampler2D cellFrames;  // RGBA float; cell k: texel 2k (T, empty), texel 2k + 1 (N, 0)
uniform float colorScale;      // the pages hold colour / colorScale
uniform vec3 holeColor;        // surface no sample describes
uniform vec3 eyeModel;         // the eye in the mesh's own coordinates
uniform bool encodeSrgb;       // true when the target expects sRGB (a canvas), false for linear

in vec3 modelPosition;
in vec4 chartGrid01;
in vec4 chartGrid23;
in vec4 weights;
flat in ivec4 charts;

out vec4 fragColor;

vec4 tableTexel(sampler2D table, int index) {
  int width = textureSize(table, 0).x;
  return texelFetch(table, ivec2(index % width, index / width), 0);
}

// The chart's colour toward d, premultiplied by whether it has data (alpha 0 or 1).
vec4 lookUp(int chart, vec2 grid, vec3 d) {
  vec4 tile = tableTexel(chartTable, 2 * chart);
  vec4 dims = tableTexel(chartTable, 2 * chart + 1);
  int n = int(tile.w), m = int(dims.x);
  if (n == 0) return vec4(0.0);
  float radius = dims.y;
  int firstCell = int(dims.z);
  vec2 g = grid * float(n) - 0.5;
  ivec2 g0 = ivec2(floor(g));
  vec2 f = g - vec2(g0);
  float scale = float(m) / (2.0 * radius);
  vec2 pageSize = vec2(textureSize(pages, 0).xy);
  vec3 sum = vec3(0.0);
  float total = 0.0;
  for (int k = 0; k < 4; ++k) {
    float w = ((k & 1) != 0 ? f.x : 1.0 - f.x) * ((k & 2) != 0 ? f.y : 1.0 - f.y);
    if (w <= 0.0) continue;
    ivec2 c = clamp(g0 + ivec2(k & 1, k >> 1), ivec2(0), ivec2(n - 1));
    int cell = firstCell + c.y * n + c.x;
    vec4 T = tableTexel(cellFrames, 2 * cell);
    if (T.w > 0.5) continue;  // an empty cell: nothing seen there
    vec3 N = tableTexel(cellFrames, 2 * cell + 1).xyz;
    vec3 B = cross(T.xyz, N);
    vec3 l = vec3(dot(d, T.xyz), dot(d, N), dot(d, B));
    if (1.0 + l.y <= 1e-6) continue;  // the far pole of the projection
    vec2 uv = l.xz / (1.0 + l.y);
    vec2 p = clamp((uv + radius) * scale - 0.5, vec2(0.0), vec2(float(m - 1)));
    vec2 texel = tile.xy + vec2(c * m) + p + 0.5;
    sum += w * texture(pages, vec3(texel / pageSize, tile.z)).rgb;
    total += w;
  }
  return total > 0.0 ? vec4(colorScale * sum / total, 1.0) : vec4(0.0);
}

vec3 srgbFromLinear(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
  vec3 d = normalize(eyeModel - modelPosition);
  vec2 grids[4] = vec2[4](chartGrid01.xy, chartGrid01.zw, chartGrid23.xy, chartGrid23.zw);
  vec4 sum = vec4(0.0);
  for (int k = 0; k < 4; ++k)
    if (charts[k] >= 0) sum += weights[k] * lookUp(charts[k], grids[k], d);
  vec3 c = sum.a > 0.0 ? sum.rgb / sum.a : holeColor;
  fragColor = vec4(encodeSrgb ? srgbFromLinear(c) : c, 1.0);
}

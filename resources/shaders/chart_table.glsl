// Per-chart and per-cell tables, as RGBA float texels read with texelFetch (shared by the slice
// and the full shader). Chart c has three texels at 3c, 3c + 1, 3c + 2:
//   slice tile (x, y, size, 0); image tile (x, y, page, cells n); (directions m, radius, first cell, 0).
// Cell k of the image representation has two texels at 2k, 2k + 1: (T, empty), (N, 0).
uniform sampler2D chartTable;
uniform sampler2D cellFrames;

vec4 tableTexel(sampler2D table, int index) {
  int width = textureSize(table, 0).x;
  return texelFetch(table, ivec2(index % width, index / width), 0);
}

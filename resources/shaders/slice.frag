// The per-eye slice (drawable::EyeSlice): one bilinear tap of the chart's texture of the colour
// toward the eye, weighted by the chart's blend weight. Texels are premultiplied, so texels
// without data (alpha 0) never bleed in; the resolve pass divides by the summed weights.
uniform sampler2D slice;

in vec3 localPosition;
in vec2 chartGrid;
in float chartWeight;
flat in int chartId;

out vec4 accumulated;

void main() {
  vec4 tile = tableTexel(chartTable, 3 * chartId);
  // Texel i lies at grid (i + 1/2) / size; beyond the outermost texel centres the value is held
  // (as the representation holds its outermost cells), and never read from a neighbouring tile.
  vec2 texel = clamp(chartGrid * tile.z, vec2(0.5), vec2(tile.z - 0.5)) + tile.xy;
  accumulated = chartWeight * texture(slice, texel / vec2(textureSize(slice, 0)));
}

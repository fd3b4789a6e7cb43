// The per-eye slice (drawable::EyeSlice): one bilinear tap per chart of the chart's texture of
// the colour toward the eye, at the texture coordinate the vertices carry. Texels are
// premultiplied, so texels without data (alpha 0) never bleed in; each tile's gutter repeats its
// edge, so taps never read a neighbouring tile.
uniform sampler2D slice;

vec2 sliceTexcoord(int k) {
  return k == 0 ? sliceTexcoord01.xy
       : k == 1 ? sliceTexcoord01.zw
       : k == 2 ? sliceTexcoord23.xy
                : sliceTexcoord23.zw;
}

// The charts with weight above `least` (or, with least < 0, the rest).
vec4 blend(float least) {
  vec4 sum = vec4(0.0);
  for (int k = 0; k < 4; ++k) {
    float w = chartWeights[k];
    vec2 uv = sliceTexcoord(k);
    if (uv.x < 0.0 || (least >= 0.0 ? w <= least : w > -least)) continue;
    sum += w * texture(slice, uv);
  }
  return sum;
}

void main() {
  // Charts with real weight first; only where none has data, those that merely contain the
  // point (drawable::kDomainWeight) answer.
  vec4 sum = blend(1e-4);
  if (sum.a == 0.0) sum = blend(-1e-4);
  writeColour(sum);
}

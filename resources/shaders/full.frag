// The reference shader: the image representation's full 4D lookup per pixel (seed section 7.2;
// compress::ImageRepresentation::stencil is the same computation). In each chart, the four cells
// around the point, each with its own local frame, give four stereographic direction
// coordinates; each is one bilinear tap of the cell's m x m direction square.
uniform sampler2DArray pages;
uniform vec3 eyeLocal;   // the eye, relative to the mesh centre (perspective)
uniform vec3 towardEye;  // unit, surface to eye (orthographic)
uniform bool orthographic;

// The chart's colour toward d, premultiplied by whether it has data (alpha 0 or 1).
vec4 lookUp(int chart, vec2 grid, vec3 d) {
  vec4 tile = tableTexel(chartTable, 3 * chart + 1);
  vec4 dims = tableTexel(chartTable, 3 * chart + 2);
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
  return total > 0.0 ? vec4(sum / total, 1.0) : vec4(0.0);
}

void main() {
  vec3 d = orthographic ? towardEye : normalize(eyeLocal - localPosition);
  vec4 sum = vec4(0.0);
  for (int k = 0; k < 4; ++k)
    if (chartIds[k] >= 0) sum += chartWeights[k] * lookUp(chartIds[k], chartGrid(k), d);
  writeColour(sum);
}

// The charts' weighted sum divided by their weights (the partition of unity over the charts that
// have data); surface without data shows the hole colour, background stays transparent.
uniform sampler2D accumulation;
uniform sampler2D depth;
uniform vec3 holeColour;
uniform vec4 background;
uniform bool encodeSrgb;  // for 8-bit targets (a window); float targets stay linear

out vec4 colour;

vec3 srgbFromLinear(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  if (texelFetch(depth, p, 0).r >= 1.0) {
    colour = encodeSrgb ? vec4(srgbFromLinear(background.rgb), background.a) : background;
    return;
  }
  vec4 a = texelFetch(accumulation, p, 0);
  vec3 c = a.a > 0.0 ? a.rgb / a.a : holeColour;
  colour = vec4(encodeSrgb ? srgbFromLinear(c) : c, 1.0);
}

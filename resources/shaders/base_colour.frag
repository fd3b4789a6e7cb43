// The base colour texture (linear after sRGB decoding), as KHR_materials_unlit shows it.
uniform sampler2D baseColour;

in vec2 texcoord;
out vec4 colour;

void main() {
  colour = vec4(texture(baseColour, texcoord).rgb, 1.0);
}

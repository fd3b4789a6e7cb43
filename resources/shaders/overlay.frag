// One colour (already encoded for the target), straight alpha; points are drawn round.
uniform vec4 overlayColour;
uniform bool roundPoints;

out vec4 colour;

void main() {
  if (roundPoints && length(gl_PointCoord - vec2(0.5)) > 0.5) discard;
  colour = overlayColour;
}

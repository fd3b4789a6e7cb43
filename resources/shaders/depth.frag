// The depth pass: only the nearest surface's depth is kept; the chart pass adds colour there.
out vec4 accumulated;

void main() {
  accumulated = vec4(0.0);
}

// What a plain glTF viewer draws of an exported asset: its base colour texture, unlit.
uniform mat4 clipFromModel;

layout(location = 0) in vec3 position;
layout(location = 1) in vec2 uv;

out vec2 texcoord;

void main() {
  texcoord = uv;
  gl_Position = clipFromModel * vec4(position, 1.0);
}

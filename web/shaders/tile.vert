#version 300 es
// One tile (or the part of an ancestor tile standing in for it): a rectangle
// of the face in image pixels, placed on screen by the camera's matrix.

in vec2 a_corner;      // corners of the unit square
uniform mat3 u_clip;   // image pixels -> clip space
uniform vec4 u_rect;   // x0, y0, x1, y1 in image pixels
uniform vec4 u_uv;     // texture coordinates at those corners

out vec2 v_uv;

void main() {
  vec2 position = mix(u_rect.xy, u_rect.zw, a_corner);
  v_uv = mix(u_uv.xy, u_uv.zw, a_corner);
  gl_Position = vec4((u_clip * vec3(position, 1.0)).xy, 0.0, 1.0);
}

#version 300 es
// Relighting in one pass. Each layer's tile is an array texture, one RGB image
// (three coefficient planes) per layer. The CPU folds the basis weights into the
// dequantisation (value = byte / 255 * scale + bias), so relighting is
//   colour = sum_j M_j * texel_j + bias      (M_j: 3x3, weight times scale)
// times the dequantised colour image for LRGB faces.

precision highp float;
precision highp sampler2DArray;

#define MAX_IMAGES 16
#define MODE_RELIGHT 0
#define MODE_NORMALS 1
#define MODE_SPECULAR 2
#define MODE_ALBEDO 3

uniform int u_mode;
uniform sampler2DArray u_relight;
uniform sampler2DArray u_normals;
uniform sampler2DArray u_albedo;
uniform int u_images;
uniform mat3 u_weights[MAX_IMAGES];
uniform vec3 u_bias;
uniform bool u_lrgb;
uniform vec3 u_colour_scale;   // the LRGB colour image's dequantisation
uniform vec3 u_colour_bias;
uniform vec3 u_layer_scale;    // the normals' or the albedo's dequantisation
uniform vec3 u_layer_bias;
uniform vec3 u_light;          // unit light, object space (specular)
uniform vec3 u_specular;       // kd, ks, exponent

in vec2 v_uv;
out vec4 colour;

vec3 relit() {
  vec3 sum = u_bias;
  for (int j = 0; j < MAX_IMAGES; j++) {
    if (j >= u_images) break;
    sum += u_weights[j] * texture(u_relight, vec3(v_uv, float(j))).rgb;
  }
  if (u_lrgb) sum *= texture(u_relight, vec3(v_uv, 0.0)).rgb * u_colour_scale + u_colour_bias;
  return sum;
}

vec3 layer(sampler2DArray planes) {
  return texture(planes, vec3(v_uv, 0.0)).rgb * u_layer_scale + u_layer_bias;
}

void main() {
  vec3 rgb;
  if (u_mode == MODE_NORMALS) {
    rgb = layer(u_normals) * 0.5 + 0.5;
  } else if (u_mode == MODE_ALBEDO) {
    rgb = layer(u_albedo);
  } else if (u_mode == MODE_SPECULAR) {
    vec3 n = layer(u_normals);
    vec3 h = normalize(u_light + vec3(0.0, 0.0, 1.0));
    float lobe = pow(max(dot(n, h) / max(length(n), 1e-6), 0.0), u_specular.z);
    rgb = u_specular.x * relit() + u_specular.y * lobe;
  } else {
    rgb = relit();
  }
  colour = vec4(clamp(rgb, 0.0, 1.0), 1.0);
}

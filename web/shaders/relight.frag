#version 300 es
// Relighting in one pass. Each layer's tile is an array texture, one RGB image
// (three coefficient planes) per layer. A mode (web/viewer/modes.js, the same
// table as builder/relume/face/modes.py) binds its layers by position: u_layer0,
// u_layer1 on texture units 0 and 1, and u_mode picks its MODE_* branch.
// The CPU folds the basis weights into the dequantisation (value = byte / 255
// * scale + bias), so relighting a layer with a weight rule is, for every basis,
//   colour = sum_j M_j * texel_j + bias      (M_j: 3x3, weight times scale)
// times the dequantised colour image for LRGB faces; a plain layer (normals,
// albedo) is dequantised only.

precision highp float;
precision highp sampler2DArray;

#define MAX_IMAGES 16
#define SCALE_STOPS 17
#define MODE_RELIGHT 0
#define MODE_NORMALS 1
#define MODE_SPECULAR 2
#define MODE_ALBEDO 3
#define MODE_SHADING 4
#define MODE_DIFFUSE_GAIN 5
#define MODE_UNSHARP_IMAGE 6
#define MODE_UNSHARP_LUMINANCE 7
#define MODE_UNSHARP_COEFFICIENTS 8
#define MODE_UNSHARP_NORMALS 9
#define MODE_DETAIL 10
#define MODE_MAP 11
#define FIELD_RELIT_CLAMPED 20
#define FIELD_RELIT 21
#define FIELD_NORMALS 22
#define FIELD_LUMINANCE 23
#define PASS_COMPOSITE 30
#define SHADING_GREY 0.8
#define LUMA vec3(0.299, 0.587, 0.114)
#define EPSILON 1e-4

uniform int u_mode;
uniform sampler2DArray u_layer0;  // the mode's layers, in its recipe's order
uniform sampler2DArray u_layer1;
uniform int u_images;
uniform mat3 u_weights[MAX_IMAGES];
uniform vec3 u_bias;
uniform bool u_lrgb;
uniform vec3 u_colour_scale;   // the LRGB colour image's dequantisation
uniform vec3 u_colour_bias;
uniform vec3 u_layer_scale;    // the mode's plain layer's dequantisation
uniform vec3 u_layer_bias;
uniform vec3 u_light;          // unit light, object space
uniform vec4 u_params;         // the mode's numbers (modes.js: modeUniforms); specular: kd, ks * s, exponent / d
uniform highp sampler2D u_table;  // diffuse-gain: the relight uniforms at u_grid^2 lights (web/viewer/atnormal.js)
uniform int u_grid;
uniform vec3 u_scale[SCALE_STOPS];  // map: the false-colour scale's stops (false_colour.py)
uniform highp sampler2D u_field;    // a neighbourhood mode's last pass: its field, and the field blurred
uniform highp sampler2D u_blurred;  // (blur.frag), premultiplied by coverage; one texel per fragment

in vec2 v_uv;
out vec4 colour;

vec3 texel(int image) {
  return texture(u_layer0, vec3(v_uv, float(image))).rgb;
}

vec3 coloured(vec3 sum) {
  return u_lrgb ? sum * (texel(0) * u_colour_scale + u_colour_bias) : sum;
}

vec3 relit() {
  vec3 sum = u_bias;
  for (int j = 0; j < MAX_IMAGES; j++) {
    if (j >= u_images) break;
    sum += u_weights[j] * texel(j);
  }
  return coloured(sum);
}

// Relit at the pixel's own normal n: the table's four nodes around n on the
// rotated octahedral map, blended bilinearly (builder/relume/face/atnormal.py).
vec3 relitAtNormal(vec3 n) {
  vec3 u = vec3(n.xy, abs(n.z));
  u /= max(abs(u.x) + abs(u.y) + abs(u.z), 1e-6);
  vec2 at = (vec2(u.x + u.y, u.y - u.x) + 1.0) * 0.5 * float(u_grid - 1);
  vec2 low = clamp(floor(at), 0.0, float(u_grid - 2));
  vec2 f = at - low;
  int node = int(low.y) * u_grid + int(low.x);
  int rows[4] = int[4](node, node + 1, node + u_grid, node + u_grid + 1);
  float w[4] = float[4]((1.0 - f.x) * (1.0 - f.y), f.x * (1.0 - f.y), (1.0 - f.x) * f.y, f.x * f.y);
  vec3 sum = vec3(0.0);
  for (int k = 0; k < 4; k++) sum += w[k] * texelFetch(u_table, ivec2(3 * u_images, rows[k]), 0).rgb;
  for (int j = 0; j < MAX_IMAGES; j++) {
    if (j >= u_images) break;
    vec3 t = texel(j);
    for (int k = 0; k < 4; k++) {
      mat3 m = mat3(texelFetch(u_table, ivec2(3 * j, rows[k]), 0).rgb, texelFetch(u_table, ivec2(3 * j + 1, rows[k]), 0).rgb,
                    texelFetch(u_table, ivec2(3 * j + 2, rows[k]), 0).rgb);
      sum += w[k] * (m * t);
    }
  }
  return coloured(sum);
}

vec3 plain(sampler2DArray planes) {
  return texture(planes, vec3(v_uv, 0.0)).rgb * u_layer_scale + u_layer_bias;
}

vec3 fieldHere() {
  return texelFetch(u_field, ivec2(gl_FragCoord.xy), 0).rgb;
}

vec3 blurHere() {
  vec4 b = texelFetch(u_blurred, ivec2(gl_FragCoord.xy), 0);
  return b.a > 0.0 ? b.rgb / max(b.a, 1e-6) : vec3(0.0);
}

float lit(vec3 n) {
  return max(dot(n, u_light) / max(length(n), 1e-6), 0.0);
}

void main() {
  vec3 rgb;
  bool field = u_mode >= FIELD_RELIT_CLAMPED;  // a first pass: the field as it is, into a float framebuffer
  if (u_mode == FIELD_RELIT_CLAMPED) {
    rgb = clamp(relit(), 0.0, 1.0);
  } else if (u_mode == FIELD_RELIT) {
    rgb = relit();
  } else if (u_mode == FIELD_NORMALS) {
    rgb = plain(u_layer1);
  } else if (u_mode == FIELD_LUMINANCE) {  // drawn once per detail light, into its channel only
    rgb = vec3(dot(clamp(relit(), 0.0, 1.0), LUMA));
  } else if (u_mode == MODE_DETAIL) {  // neighbourhood.py's detail: each light's detail weighted by its size
    vec3 d = fieldHere() - blurHere();
    rgb = relit() + u_params.x * dot(d, abs(d)) / max(dot(abs(d), vec3(1.0)), 1e-6);
  } else if (u_mode == MODE_UNSHARP_IMAGE || u_mode == MODE_UNSHARP_COEFFICIENTS) {  // neighbourhood.py's unsharp
    vec3 f = fieldHere();
    rgb = f + u_params.x * (f - blurHere());
  } else if (u_mode == MODE_UNSHARP_LUMINANCE) {
    vec3 f = fieldHere();
    rgb = f + u_params.x * dot(f - blurHere(), LUMA);
  } else if (u_mode == MODE_UNSHARP_NORMALS) {  // layers: relight, normals; neighbourhood.py's normals_unsharp
    vec3 f = fieldHere();
    vec3 sharper = f + u_params.x * (f - blurHere());
    rgb = relit() + relitAtNormal(plain(u_layer1)) * (lit(sharper) - lit(f));
  } else if (u_mode == MODE_NORMALS) {          // layers: normals
    rgb = plain(u_layer0) * 0.5 + 0.5;
  } else if (u_mode == MODE_ALBEDO) {    // layers: albedo
    rgb = plain(u_layer0);
  } else if (u_mode == MODE_SPECULAR) {  // layers: relight, normals; RTIViewer's lobe, times the mean relit value
    vec3 n = plain(u_layer1);
    vec3 h = normalize(u_light + vec3(0.0, 0.0, 1.0));
    float lobe = pow(clamp(dot(n, h) / max(length(n), 1e-6), 0.0, 1.0), u_params.z);
    vec3 c = relit();
    rgb = u_params.x * c + u_params.y * (c.r + c.g + c.b) / 3.0 * lobe;
  } else if (u_mode == MODE_SHADING) {   // layers: normals
    rgb = vec3(lit(plain(u_layer0)) * SHADING_GREY);
  } else if (u_mode == MODE_DIFFUSE_GAIN) {  // layers: relight, normals; modes.py's diffuse_gain
    vec3 c = relit();
    float ratio = max(dot(c, LUMA), 0.0) / max(dot(relitAtNormal(plain(u_layer1)), LUMA), EPSILON);
    rgb = c * pow(max(ratio, EPSILON), u_params.x - 1.0);
  } else if (u_mode == PASS_COMPOSITE) { // one source of a false-colour composite (composite.py), into its channel
    vec3 c = clamp(relit(), 0.0, 1.0);
    int p = int(u_params.x);
    rgb = vec3(p == 3 ? dot(c, LUMA) : c[p]);
  } else if (u_mode == MODE_MAP) {       // layers: a map; its stored fraction between the scale's ends
    float t = (texture(u_layer0, vec3(v_uv, 0.0)).r - u_params.x) / max(u_params.y - u_params.x, EPSILON);
    float x = clamp(t, 0.0, 1.0) * float(SCALE_STOPS - 1);
    int low = min(int(x), SCALE_STOPS - 2);
    rgb = mix(u_scale[low], u_scale[low + 1], x - float(low));
  } else {                               // MODE_RELIGHT, layers: relight
    rgb = relit();
  }
  colour = vec4(field ? rgb : clamp(rgb, 0.0, 1.0), 1.0);
}

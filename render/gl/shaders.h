// GLSL 3.30 sources of the renderer's two programs.
#pragma once

namespace drape::render::shaders {

// depth from the shadow-casting light
inline const char* kShadowVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_light_vp;
void main() { gl_Position = u_light_vp * vec4(a_pos, 1.0); }
)";
inline const char* kShadowFragment = R"(#version 330 core
void main() {}
)";

// lit pass: Blinn-Phong or the cloth model per pixel, two-sided cloth, percentage-closer
// shadow lookups, exposure and the filmic curve. The renderer compiles it four times, with
// CLOTH and SOFT defined 0 or 1 (inserted after the version line): llvmpipe pays for code
// behind a uniform branch as if it ran, so each program holds only what it uses
inline const char* kLitVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in vec2 a_uv;
uniform mat4 u_view_proj;
uniform mat4 u_light_vp;
out vec3 v_world;
out vec3 v_normal;
out vec4 v_light;
out vec3 v_color;
out vec2 v_uv;
void main() {
  v_world = a_pos;
  v_normal = a_normal;
  v_color = a_color;
  v_uv = a_uv;
  v_light = u_light_vp * vec4(a_pos, 1.0);
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";
inline const char* kLitFragment = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec4 v_light;
in vec3 v_color;
in vec2 v_uv;
uniform vec3 u_front;
uniform vec3 u_back;
uniform float u_specular;
uniform float u_shininess;
uniform float u_roughness;
uniform float u_sheen;
uniform float u_sheen_roughness;
uniform float u_exposure;     // 2^exposure_ev
uniform int u_filmic;
uniform int u_unlit;
uniform int u_two_sided;
uniform vec3 u_cam_pos;
uniform vec3 u_ambient;
uniform int u_num_lights;
uniform vec3 u_light_dir[4];
uniform vec3 u_light_color[4];
uniform int u_shadow_light;
uniform sampler2DShadow u_shadow_map;
uniform float u_shadow_texel;
uniform sampler2D u_shadow_depth;  // the same map, raw depth (the blocker search)
uniform float u_light_tan;         // tan of the shadow light's angular radius; 0: hard
uniform float u_light_extent_m;    // the shadow map's side, m
uniform float u_light_depth_m;     // its depth range, m
uniform float u_caster_near;       // the nearest shadow caster's depth in the map
uniform int u_vertex_color;   // 1: albedo (both sides) from the per-vertex colour
uniform int u_textured;       // 1: front albedo times the texture at uv / tile
uniform sampler2D u_texture;  // sRGB texture: sampled in linear light
uniform vec2 u_tile;          // one texture repeat, in uv units (m)
out vec4 o_color;

#if SOFT
// 4, 8 and 16 taps spread evenly over the unit disc (Vogel's golden-angle spiral, tap k at
// radius sqrt((k + 0.5) / n) and angle 2.39996 k: equal areas), turned per pixel by
// interleaved gradient noise (Jimenez 2014) so that the taps' steps become a fine grain
// the samples average, fixed by the pixel's position
const vec2 TAPS4[4] = vec2[](vec2(0.353553, 0.000000), vec2(-0.451544, 0.413652), vec2(0.069116, -0.787542),
                             vec2(0.569142, 0.742346));
const vec2 TAPS8[8] = vec2[](vec2(0.250000, 0.000000), vec2(-0.319290, 0.292496), vec2(0.048872, -0.556877),
                             vec2(0.402444, 0.524918), vec2(-0.738535, -0.130636), vec2(0.699605, -0.445031),
                             vec2(-0.234004, 0.870484), vec2(-0.446271, -0.859268));
const vec2 TAPS16[16] = vec2[](vec2(0.176777, 0.000000), vec2(-0.225772, 0.206826), vec2(0.034558, -0.393771),
                               vec2(0.284571, 0.371173), vec2(-0.522223, -0.092374), vec2(0.494695, -0.314685),
                               vec2(-0.165466, 0.615525), vec2(-0.315561, -0.607594), vec2(0.684642, 0.250030),
                               vec2(-0.712256, 0.294009), vec2(0.343355, -0.733729), vec2(0.253730, 0.808932),
                               vec2(-0.764746, -0.443186), vec2(0.897134, -0.197232), vec2(-0.547507, 0.778772),
                               vec2(-0.126487, -0.976090));

// percentage-closer soft shadows: the mean depth of the blockers within the disc the light
// subtends from this point, then a filter as wide as the penumbra they cast here
float soft_visibility(vec3 p, float bias) {
  float turn = 6.2831853 * fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
  mat2 spin = mat2(cos(turn), sin(turn), -sin(turn), cos(turn));
  // uv: a blocker as near the light as the nearest caster shadows this point from this far
  float reach = u_light_tan * max(p.z - u_caster_near, 0.0) * u_light_depth_m / u_light_extent_m;
  float blockers = 0.0, depth = 0.0;
  for (int k = 0; k < 8; ++k) {
    float d = texture(u_shadow_depth, p.xy + (spin * TAPS8[k]) * reach).r;
    if (d < p.z - bias) {
      depth += d;
      blockers += 1.0;
    }
  }
  if (blockers == 0.0) return 1.0;  // nothing between this point and the light: lit
  float gap_m = (p.z - depth / blockers) * u_light_depth_m;
  float radius = max(u_light_tan * gap_m / u_light_extent_m, u_shadow_texel);
  // four taps first: all in shadow (the umbra) or all lit, and that is the answer
  float first = 0.0;
  for (int k = 0; k < 4; ++k) first += texture(u_shadow_map, vec3(p.xy + (spin * TAPS4[k]) * radius, p.z - bias));
  if (first == 0.0 || first == 4.0) return 0.25 * first;
  float lit = 0.0;
  for (int k = 0; k < 16; ++k) lit += texture(u_shadow_map, vec3(p.xy + (spin * TAPS16[k]) * radius, p.z - bias));
  return lit / 16.0;
}
#endif

float visibility(float ndl) {
  vec3 p = v_light.xyz / v_light.w * 0.5 + 0.5;
  if (p.x < 0.0 || p.x > 1.0 || p.y < 0.0 || p.y > 1.0 || p.z > 1.0) return 1.0;
  float bias = u_shadow_texel * (1.0 + 2.0 * sqrt(max(0.0, 1.0 - ndl * ndl)) / max(ndl, 0.2));
#if SOFT
  return soft_visibility(p, bias);
#endif
  // four bilinear comparisons half a texel apart: a smooth 3 x 3 texel footprint
  float lit = 0.0;
  for (int k = 0; k < 4; ++k) {
    vec2 o = vec2((k & 1) == 0 ? -0.5 : 0.5, k < 2 ? -0.5 : 0.5) * u_shadow_texel;
    lit += texture(u_shadow_map, vec3(p.xy + o, p.z - bias));
  }
  return 0.25 * lit;
}

const float PI = 3.14159265358979;

#if CLOTH
// render::cloth_brdf, term for term: diffuse, GGX specular with Schlick's Fresnel, Charlie sheen
vec3 cloth_light(vec3 albedo, vec3 n, vec3 l, vec3 v, float ndl) {
  vec3 h = normalize(l + v);
  float ndv = max(dot(n, v), 1e-4), ndh = max(dot(n, h), 0.0), ldh = max(dot(l, h), 0.0);
  float a = max(u_roughness * u_roughness, 1e-4), a2 = a * a;
  float d = ndh * ndh * (a2 - 1.0) + 1.0;
  float ggx = a2 / (PI * d * d);
  float vis = 0.5 / (ndl * sqrt(ndv * ndv * (1.0 - a2) + a2) + ndv * sqrt(ndl * ndl * (1.0 - a2) + a2));
  float fresnel = u_specular + (1.0 - u_specular) * pow(1.0 - ldh, 5.0);
  float spec = PI * ggx * vis * fresnel * ndl;
  float inv_r = 1.0 / max(u_sheen_roughness, 0.07);
  float charlie = (2.0 + inv_r) * pow(max(1.0 - ndh * ndh, 0.0), 0.5 * inv_r) / (2.0 * PI);
  float neubelt = 1.0 / (4.0 * (ndl + ndv - ndl * ndv));
  vec3 tint = albedo / max(max(albedo.r, albedo.g), max(albedo.b, 1e-4));
  return albedo * ndl + vec3(spec) + (u_sheen * PI * charlie * neubelt * ndl) * tint;
}
#endif

vec3 filmic(vec3 x) {
  x = max(x, vec3(0.0));
  return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

void main() {
  vec3 front = u_vertex_color == 1 ? v_color : u_front;
  if (u_textured == 1) front *= texture(u_texture, v_uv / u_tile).rgb;
  if (u_unlit == 1) {
    o_color = vec4(front, 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  vec3 albedo = front;
  if (!gl_FrontFacing && u_two_sided == 1) {
    n = -n;
    albedo = u_vertex_color == 1 ? v_color : u_back;
  }
  vec3 v = normalize(u_cam_pos - v_world);
  vec3 color = u_ambient * albedo;
  for (int i = 0; i < 4; ++i) {
    if (i >= u_num_lights) break;
    vec3 l = -u_light_dir[i];
    float ndl = dot(n, l);
    if (ndl <= 0.0) continue;
    float vis = (i == u_shadow_light) ? visibility(ndl) : 1.0;
#if CLOTH
    color += u_light_color[i] * cloth_light(albedo, n, l, v, ndl) * vis;
#else
    float spec = 0.0;
    if (u_specular > 0.0) spec = u_specular * pow(max(dot(n, normalize(l + v)), 0.0), u_shininess);
    color += u_light_color[i] * (albedo * ndl + vec3(spec)) * vis;
#endif
  }
  color *= u_exposure;
  if (u_filmic == 1) color = filmic(color);
  o_color = vec4(color, 1.0);
}
)";

}  // namespace drape::render::shaders

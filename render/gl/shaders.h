// GLSL 3.30 sources of the renderer's programs.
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

// ambient occlusion, first pass: every mesh's view-space position and normal (turned to
// face the camera: a two-sided sheet's back, a closed mesh seen from inside) at the
// occlusion's resolution
inline const char* kGeometryVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform int u_ortho;
uniform float u_depth_offset_m;  // Mesh::depth_offset_m: farther from the eye in the depth test only
out vec3 v_view;
out vec3 v_view_normal;
void main() {
  vec4 p = u_view * vec4(a_pos, 1.0);
  v_view = p.xyz;
  v_view_normal = mat3(u_view) * a_normal;
  vec3 q = p.xyz;
  if (u_depth_offset_m > 0.0) q += u_depth_offset_m * (u_ortho == 1 ? vec3(0.0, 0.0, -1.0) : normalize(q));
  gl_Position = u_proj * vec4(q, 1.0);
}
)";
inline const char* kGeometryFragment = R"(#version 330 core
in vec3 v_view;
in vec3 v_view_normal;
uniform int u_ortho;
layout(location = 0) out vec4 o_position;
layout(location = 1) out vec4 o_normal;
void main() {
  vec3 n = normalize(v_view_normal);
  vec3 to_camera = u_ortho == 1 ? vec3(0.0, 0.0, 1.0) : -v_view;
  if (dot(n, to_camera) < 0.0) n = -n;
  o_position = vec4(v_view, 1.0);  // w = 1: covered (the clear leaves 0)
  o_normal = vec4(n, 0.0);
}
)";

// a triangle that covers the viewport, for the full-screen passes
inline const char* kFullScreenVertex = R"(#version 330 core
void main() {
  vec2 p = vec2((gl_VertexID & 1) == 1 ? 3.0 : -1.0, (gl_VertexID & 2) == 2 ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

// the shadow map's lookups (the source text at //@shadow_lookup in the programs that use it:
// the lit pass, and the occlusion pass where it draws a soft light's shadow)
inline const char* kShadowLookup = R"(uniform sampler2DShadow u_shadow_map;
uniform float u_shadow_texel;
uniform float u_texel_depth;       // a texel's width in the map's depth units (its bias's scale)
uniform sampler2D u_shadow_depth;  // the same map, raw depth (the blocker search)
uniform float u_light_tan;         // tan of the shadow light's angular radius; 0: hard
uniform float u_light_extent_m;    // the shadow map's side, m
uniform float u_light_depth_m;     // its depth range, m
uniform float u_caster_near;       // the nearest shadow caster's depth in the map
uniform mat3 u_normal_to_map;      // a normal to the normal of its plane in the map's (uv, depth)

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
// subtends from this point, then a filter as wide as the penumbra they cast here. Each tap
// compares against the receiver's own plane where it lands (its depth p.z + grad . offset,
// grad the plane's depth gradient over the map's uv), or a sloped sheet would shadow
// itself in a grain of dots over the wide disc
float soft_visibility(vec3 p, float bias, vec2 grad) {
  float turn = 6.2831853 * fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
  mat2 spin = mat2(cos(turn), sin(turn), -sin(turn), cos(turn));
  // uv: a blocker as near the light as the nearest caster shadows this point from this far
  float reach = u_light_tan * max(p.z - u_caster_near, 0.0) * u_light_depth_m / u_light_extent_m;
  float blockers = 0.0, depth = 0.0;
  for (int k = 0; k < 8; ++k) {
    vec2 o = (spin * TAPS8[k]) * reach;
    float d = texture(u_shadow_depth, p.xy + o).r;
    if (d < p.z - bias + dot(grad, o)) {
      depth += d;
      blockers += 1.0;
    }
  }
  if (blockers == 0.0) return 1.0;  // nothing between this point and the light: lit
  float gap_m = (p.z - depth / blockers) * u_light_depth_m;
  float radius = max(u_light_tan * gap_m / u_light_extent_m, u_shadow_texel);
  // four taps first: in a penumbra a few texels wide, all in shadow (the umbra) or all lit
  // is the answer; in a wider one four agreeing taps are no evidence (at 80 % lit, two
  // pixels in five would find all four lit), so the sixteen decide there, the four with them
  float first = 0.0;
  for (int k = 0; k < 4; ++k) {
    vec2 o = (spin * TAPS4[k]) * radius;
    first += texture(u_shadow_map, vec3(p.xy + o, p.z - bias + dot(grad, o)));
  }
  bool narrow = radius < 4.0 * u_shadow_texel;
  if (narrow && (first == 0.0 || first == 4.0)) return 0.25 * first;
  float lit = 0.0;
  for (int k = 0; k < 16; ++k) {
    vec2 o = (spin * TAPS16[k]) * radius;
    lit += texture(u_shadow_map, vec3(p.xy + o, p.z - bias + dot(grad, o)));
  }
  return narrow ? lit / 16.0 : (lit + first) / 20.0;
}
#endif

// the shadow light's visibility at the point at light_clip (its position in the light's
// clip space) on a surface with normal n (in the frame u_normal_to_map takes) and n.l = ndl:
// 1 lit, 0 in shadow
float visibility(vec4 light_clip, float ndl, vec3 n) {
  vec3 p = light_clip.xyz / light_clip.w * 0.5 + 0.5;
  if (p.x < 0.0 || p.x > 1.0 || p.y < 0.0 || p.y > 1.0 || p.z > 1.0) return 1.0;
  // a texel's width, more on a slope: in depth units, so it stays a few millimetres however
  // deep the map's range (a floor quad's far corners) is
  float bias = u_texel_depth * (1.0 + 2.0 * sqrt(max(0.0, 1.0 - ndl * ndl)) / max(ndl, 0.2));
#if SOFT
  // the plane through the point with normal n in the map's (uv, depth): m . (q - q0) = 0, so
  // depth changes by -m.xy / m.z over uv (the same for -n); no steeper than a 5:1 slope
  vec3 m = u_normal_to_map * n;
  vec2 grad = -m.xy / (abs(m.z) > 1e-6 ? m.z : 1e-6);
  float steepest = 5.0 * u_light_extent_m / u_light_depth_m, g = length(grad);
  if (g > steepest) grad *= steepest / g;
  return soft_visibility(p, bias, grad);
#endif
  // four bilinear comparisons half a texel apart: a smooth 3 x 3 texel footprint
  float lit = 0.0;
  for (int k = 0; k < 4; ++k) {
    vec2 o = vec2((k & 1) == 0 ? -0.5 : 0.5, k < 2 ? -0.5 : 0.5) * u_shadow_texel;
    lit += texture(u_shadow_map, vec3(p.xy + o, p.z - bias));
  }
  return 0.25 * lit;
}
)";

// ambient occlusion, second pass: the obscurance of each pixel's point P with normal n from
// 12 points Q of the depth buffer within a disc of radius_m around it (as projected at P's
// depth), v = Q - P: A = max(0, 1 - 5 strength / 12 sum_i (1 - |v|^2 / radius^2)+ max(0, n.v/|v| - bias)).
// A flat surface occludes nothing (n.v = 0), points beyond radius_m nothing; the 5 makes
// the bottom of a right-angled crease seen from 45 degrees come out 0.52, where the
// cosine-weighted visibility is 0.5. Writes A and P's view depth (the blur and the lit pass
// weigh neighbours by depth). With SHADOW defined 1 (a soft light: SOFT too) also the shadow
// light's visibility of P, which the blur smooths with A and the lit pass reads with it:
// the soft shadow's many taps at a quarter of the pixels, once each
inline const char* kOcclusionFragment = R"(#version 330 core
#if SHADOW
uniform mat4 u_view_to_light;  // view space to the shadow light's clip space
uniform vec3 u_to_light_view;  // towards the shadow light, in view space
//@shadow_lookup
#endif
uniform sampler2D u_position;
uniform sampler2D u_normal;
uniform float u_radius_m;
uniform float u_strength;
uniform float u_bias;
uniform float u_px_per_m;  // orthographic: pixels a metre; perspective: at 1 m from the eye
uniform int u_ortho;
out vec4 o_ao;
const vec2 TAPS12[12] = vec2[](vec2(0.204124, 0.000000), vec2(-0.260699, 0.238822), vec2(0.039904, -0.454688),
                               vec2(0.328595, 0.428593), vec2(-0.603011, -0.106664), vec2(0.571225, -0.363367),
                               vec2(-0.191064, 0.710747), vec2(-0.364379, -0.701590), vec2(0.790557, 0.288710),
                               vec2(-0.822442, 0.339492), vec2(0.396472, -0.847237), vec2(0.292982, 0.934074));
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 p = texelFetch(u_position, px, 0);
  if (p.w == 0.0) {
    o_ao = vec4(1.0, 0.0, 0.0, 0.0);  // no surface: nothing to occlude, depth 0 marks it
    return;
  }
  vec3 n = texelFetch(u_normal, px, 0).xyz;
  float r_px = u_radius_m * (u_ortho == 1 ? u_px_per_m : u_px_per_m / max(-p.z, 1e-4));
  ivec2 size = textureSize(u_position, 0);
  r_px = min(r_px, 0.25 * float(size.y));  // a surface close to the eye: no wider than a quarter of the view
  float turn = 6.2831853 * fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
  mat2 spin = mat2(cos(turn), sin(turn), -sin(turn), cos(turn));
  float r2 = u_radius_m * u_radius_m, sum = 0.0;
  for (int k = 0; k < 12; ++k) {
    ivec2 q = ivec2(floor(gl_FragCoord.xy + (spin * TAPS12[k]) * r_px));
    if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) continue;
    vec4 s = texelFetch(u_position, q, 0);
    if (s.w == 0.0) continue;
    vec3 v = s.xyz - p.xyz;
    float vv = dot(v, v);
    if (vv >= r2 || vv == 0.0) continue;
    sum += (1.0 - vv / r2) * max(0.0, dot(n, v) * inversesqrt(vv) - u_bias);
  }
#if SHADOW
  // the map's answer on either side of a sheet (the lit pass lights only the side facing the
  // light): a sheet's edge, where both sides meet at one depth, takes no dark rim from its back
  float ndl = abs(dot(n, u_to_light_view));
  float shadow = visibility(u_view_to_light * vec4(p.xyz, 1.0), ndl, n);
#else
  float shadow = 0.0;
#endif
  o_ao = vec4(max(0.0, 1.0 - u_strength * 5.0 * sum / 12.0), -p.z, shadow, 0.0);
}
)";

// ambient occlusion, third pass (twice, across then down): a 5-tap Gaussian over neighbours
// of about the same depth, so the taps' per-pixel turn becomes a smooth shade and no
// occlusion bleeds across a silhouette; the same for the soft shadow where the occlusion
// pass drew it
inline const char* kOcclusionBlurFragment = R"(#version 330 core
uniform sampler2D u_source;
uniform ivec2 u_step;
uniform float u_depth_tolerance_m;
out vec4 o_ao;
const float W[3] = float[](0.375, 0.25, 0.0625);
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  ivec2 size = textureSize(u_source, 0);
  vec3 c = texelFetch(u_source, px, 0).rgb;  // the occlusion, its depth, the shadow
  if (c.g == 0.0) {
    o_ao = vec4(c, 0.0);
    return;
  }
  vec2 sum = vec2(0.0);
  float weight = 0.0;
  for (int i = -2; i <= 2; ++i) {
    vec3 s = texelFetch(u_source, clamp(px + i * u_step, ivec2(0), size - 1), 0).rgb;
    if (s.g == 0.0) continue;
    float w = W[abs(i)] * max(0.0, 1.0 - abs(s.g - c.g) / u_depth_tolerance_m);
    sum += w * s.rb;
    weight += w;
  }
  vec2 blurred = weight > 0.0 ? sum / weight : c.rb;
  o_ao = vec4(blurred.x, c.g, blurred.y, 0.0);
}
)";

// lit pass: Blinn-Phong or the cloth model per pixel, two-sided cloth, percentage-closer
// shadow lookups, ambient occlusion, exposure and the filmic curve. llvmpipe runs both sides
// of a branch on a uniform (every pixel of a block under a mask), so the renderer compiles
// one program for each combination a picture uses, with its switches defined after the
// version line: CLOTH, SOFT, AO, TEXTURED, NORMAL_MAPPED, VERTEX_COLOR, UNLIT and TWO_SIDED
// 0 or 1, NUM_LIGHTS 0..4 and SHADOW_LIGHT the shadow-casting light's index (-1: none). Each
// program then holds only what it uses, and the shadow lookups run once, for that light
inline const char* kLitVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in vec2 a_uv;
uniform mat4 u_view_proj;
uniform mat4 u_light_vp;
uniform vec3 u_cam_pos;
uniform vec3 u_cam_forward;      // the camera's unit forward (also the occlusion lookup's depth axis)
uniform int u_ortho;
uniform float u_depth_offset_m;  // Mesh::depth_offset_m: moved along its ray from the eye, which keeps its pixel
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
  vec3 q = a_pos;
  if (u_depth_offset_m > 0.0) q += u_depth_offset_m * (u_ortho == 1 ? u_cam_forward : normalize(a_pos - u_cam_pos));
  gl_Position = u_view_proj * vec4(q, 1.0);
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
uniform vec3 u_cam_pos;
uniform vec3 u_ambient;
uniform vec3 u_sh[9];         // the environment's irradiance over pi on the 9 harmonics (IrradianceSH)
uniform vec3 u_light_dir[4];
uniform vec3 u_light_color[4];
out vec4 o_color;
// VERTEX_COLOR: the albedo (both sides) from the per-vertex colour
#if TEXTURED
uniform sampler2D u_texture;  // sRGB texture, sampled in linear light: the front albedo times it at uv / tile
uniform vec2 u_tile;          // one texture repeat, in uv units (m)
#endif
#if NORMAL_MAPPED
uniform sampler2D u_normal_map;  // the normal perturbed by it at uv / u_normal_tile
uniform float u_normal_tile;
uniform float u_normal_strength;
#endif

// SCREEN_SHADOW: a soft light's shadow drawn by the occlusion pass (its b), not looked up here
#if AO && SOFT
#define SCREEN_SHADOW 1
#define OCCLUSION_T vec2
#define OCCLUSION_OF(s) s.rb
#else
#define SCREEN_SHADOW 0
#define OCCLUSION_T float
#define OCCLUSION_OF(s) s.r
#endif
#if AO
uniform sampler2D u_ao;       // r: the occlusion, g: its point's view depth (0: no surface), b: the soft shadow
uniform vec2 u_ao_scale;      // occlusion pixels per picture pixel
uniform vec3 u_cam_forward;
uniform float u_ao_depth_tolerance_m;
// the occlusion (and the screen shadow) at this pixel from the four nearest of its
// (coarser) pixels, each weighed by its bilinear weight and by how near its depth is to
// this fragment's: an edge keeps the occlusion of its own side
OCCLUSION_T occlusion() {
  float z = dot(v_world - u_cam_pos, u_cam_forward);
  vec2 c = gl_FragCoord.xy * u_ao_scale - 0.5;
  ivec2 b = ivec2(floor(c));
  vec2 f = c - vec2(b);
  ivec2 size = textureSize(u_ao, 0);
  OCCLUSION_T sum = OCCLUSION_T(0.0);
  float weight = 0.0;
  for (int k = 0; k < 4; ++k) {
    ivec2 o = ivec2(k & 1, k >> 1);
    vec4 s = texelFetch(u_ao, clamp(b + o, ivec2(0), size - 1), 0);
    if (s.g == 0.0) continue;
    float bilinear = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
    float w = bilinear * max(1e-3, 1.0 - abs(s.g - z) / u_ao_depth_tolerance_m);
    sum += w * OCCLUSION_OF(s);
    weight += w;
  }
  return weight > 0.0 ? sum / weight : OCCLUSION_T(1.0);
}
#endif

#if !SCREEN_SHADOW
//@shadow_lookup
#endif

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

// IrradianceSH::at: the harmonics of render/image/environment.h at n, clamped at 0
vec3 environment_light(vec3 n) {
  vec3 e = u_sh[0] * 0.282095 + (u_sh[1] * n.y + u_sh[2] * n.z + u_sh[3] * n.x) * 0.488603 +
           (u_sh[4] * (n.x * n.y) + u_sh[5] * (n.y * n.z) + u_sh[7] * (n.x * n.z)) * 1.092548 +
           u_sh[6] * (0.315392 * (3.0 * n.z * n.z - 1.0)) + u_sh[8] * (0.546274 * (n.x * n.x - n.y * n.y));
  return max(e, vec3(0.0));
}

vec3 filmic(vec3 x) {
  x = max(x, vec3(0.0));
  return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

#if NORMAL_MAPPED
// n perturbed by the normal map in the frame of the uvs: the tangent (+u) and bitangent
// (+v) from the screen-space derivatives of position and uv (Schueler's cotangent frame);
// n where the uvs do not change (no derivative)
vec3 mapped_normal(vec3 n) {
  vec3 t = texture(u_normal_map, v_uv / u_normal_tile).rgb * 2.0 - 1.0;
  t.xy *= u_normal_strength;
  vec3 dp1 = dFdx(v_world), dp2 = dFdy(v_world);
  vec2 duv1 = dFdx(v_uv), duv2 = dFdy(v_uv);
  vec3 dp2perp = cross(dp2, n), dp1perp = cross(n, dp1);
  vec3 tu = dp2perp * duv1.x + dp1perp * duv2.x;
  vec3 tv = dp2perp * duv1.y + dp1perp * duv2.y;
  float m = max(dot(tu, tu), dot(tv, tv));
  if (!(m > 0.0)) return n;
  float inv = inversesqrt(m);
  return normalize(tu * (inv * t.x) + tv * (inv * t.y) + n * t.z);
}
#endif

void main() {
#if VERTEX_COLOR
  vec3 front = v_color;
#else
  vec3 front = u_front;
#endif
#if TEXTURED
  front *= texture(u_texture, v_uv / u_tile).rgb;
#endif
#if UNLIT
  o_color = vec4(front, 1.0);
#else
  vec3 n = normalize(v_normal);
#if NORMAL_MAPPED
  n = mapped_normal(n);
#endif
  vec3 albedo = front;
#if TWO_SIDED
  if (!gl_FrontFacing) {
    n = -n;
#if !VERTEX_COLOR
    albedo = u_back;
#endif
  }
#endif
  vec3 v = normalize(u_cam_pos - v_world);
#if SCREEN_SHADOW
  vec2 occluded = occlusion();
  float ao = occluded.x;
#elif AO
  float ao = occlusion();  // the ambient light and the lights that cast no shadow
#else
  float ao = 1.0;
#endif
  vec3 color = (u_ambient + environment_light(n)) * albedo * ao;
#if SHADOW_LIGHT >= 0 && SCREEN_SHADOW
  float shadow = occluded.y;
#elif SHADOW_LIGHT >= 0
  // the shadow lookups once, outside the loop (inside it they would run for every light)
  float ndl_shadow = dot(n, -u_light_dir[SHADOW_LIGHT]);
  float shadow = ndl_shadow > 0.0 ? visibility(v_light, ndl_shadow, n) : 0.0;
#endif
  for (int i = 0; i < NUM_LIGHTS; ++i) {
    vec3 l = -u_light_dir[i];
    float ndl = dot(n, l);
    if (ndl > 0.0) {
#if SHADOW_LIGHT >= 0
      float vis = i == SHADOW_LIGHT ? shadow : ao;
#else
      float vis = ao;
#endif
#if CLOTH
      color += u_light_color[i] * cloth_light(albedo, n, l, v, ndl) * vis;
#else
      float spec = 0.0;
      if (u_specular > 0.0) spec = u_specular * pow(max(dot(n, normalize(l + v)), 0.0), u_shininess);
      color += u_light_color[i] * (albedo * ndl + vec3(spec)) * vis;
#endif
    }
  }
  color *= u_exposure;
  if (u_filmic == 1) color = filmic(color);
  o_color = vec4(color, 1.0);
#endif
}
)";

// one colour, written as it is (the framebuffer's sRGB encoding off): a backdrop in open
// view, whose lit colour the lit program gave at one of its pixels (with kLitVertex, so
// that its depth is the lit pass's)
inline const char* kFlatFragment = R"(#version 330 core
uniform vec4 u_color;
out vec4 o_color;
void main() { o_color = u_color; }
)";

}  // namespace drape::render::shaders

// A parametric dress form: a closed, smooth torso (top of the legs, hips, waist, bust,
// shoulders, neck) built from body girths, for draping without an imported mannequin.
#pragma once

#include "sim/collision/triangle_mesh.h"

namespace drape {

/// Measurements in metres (defaults: a women's EU size 38, bust 88 cm, waist 70 cm,
/// hips 96 cm, stature 1.68 m).
struct DressFormSpec {
  Real height_m = 1.68;  ///< stature of the person the form stands for; sets the levels
  Real bust_m = 0.88;    ///< bust girth
  Real waist_m = 0.70;   ///< waist girth
  Real hip_m = 0.96;     ///< hip girth
  Index triangles = 15000;  ///< about this many faces
  Vec3 base_m = Vec3::Zero();  ///< where the form's axis meets the floor (y up)
};

/// The heights (m above base) at which girths are specified: top of the legs, hip,
/// waist, bust, shoulder, base and top of the neck (fractions of stature from
/// standard proportions: 0.47, 0.52, 0.62, 0.72, 0.81, 0.84, 0.88).
struct DressFormLevels {
  Real legs, hip, waist, bust, shoulder, neck_base, neck_top;
};
DressFormLevels dress_form_levels(const DressFormSpec& spec);

/// The form as rings of superellipse cross sections (wider than deep) stacked along y,
/// each scaled so that its polygon's perimeter is the girth interpolated between the
/// levels (cosine blends: flat at the bust, waist and hip, where the girths are
/// extremal), closed by fans at the bottom and the neck. The bust, waist and hip levels
/// are rings, so a horizontal slice there measures the requested girth exactly.
/// Throws std::invalid_argument for non-positive or implausible measurements
/// (waist above bust or hip, under 1,000 triangles).
TriangleMesh make_dress_form(const DressFormSpec& spec);

/// Perimeter of the mesh's section by the plane y = height (m): the length of the
/// segments where faces cross the plane.
Real section_perimeter(const TriangleMesh& mesh, Real height_m);

/// The largest horizontal distance (m) from the vertical axis through axis_m of the
/// points where the plane y = height (m) cuts the mesh's edges (0: the plane misses it).
Real section_radius(const TriangleMesh& mesh, Real height_m, const Vec3& axis_m);

}  // namespace drape

// Vec3f: the renderer's three floats (linear or sRGB colours, positions and directions
// in metres), shared by the images' colour scales and the draw list.
#pragma once

#include <Eigen/Core>

namespace drape::render {

using Vec3f = Eigen::Vector3f;

}  // namespace drape::render

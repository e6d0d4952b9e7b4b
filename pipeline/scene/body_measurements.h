// A body's measurements (GarmentCode's YAML: a `body:` mapping of names to centimetres)
// and the heights the garment stage derives from them.
#pragma once

#include <map>
#include <string>

#include "sim/core/types.h"

namespace drape {

struct BodyMeasurements {
  std::string file;
  /// name -> (value in cm, 1-based line of the file); from the `body:` mapping when the
  /// file has one, else from the top-level mapping
  std::map<std::string, std::pair<Real, int>> cm;
  /// the value of `key`, cm; throws SceneError naming the file and the key when absent
  Real at_cm(const std::string& key) const;
};

/// Reads a measurement file. Throws SceneError naming the file, the line and the key for a
/// file that cannot be read, is not YAML, has no mapping of names to numbers, or gives a
/// value that is not a finite number.
BodyMeasurements read_body_measurements(const std::string& path);

/// The natural waist's height above the soles, cm, as GarmentCode defines it:
/// height - head_l - waist_line (the mean body: 171.99 - 26.3262 - 36.8913 = 108.7725).
Real waist_height_cm(const BodyMeasurements& m);

}  // namespace drape

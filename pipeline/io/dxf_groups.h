// DXF's text encoding read as its group code / value pairs, for the outline reader and
// the AAMA/ASTM pattern reader.
#pragma once

#include <string>
#include <vector>

namespace drape {

/// One group: its code, its value (white space trimmed) and the file line of the code.
struct DxfGroup {
  int code = 0;
  std::string value;
  int line = 0;
};

/// The file's groups in order. Throws std::runtime_error naming the file (and the line)
/// when it cannot be opened or a group code is not a number from -5 to 1071 (not a DXF
/// text file; binary DXF is not read).
std::vector<DxfGroup> read_dxf_groups(const std::string& path);

/// A group's value as a number; throws std::runtime_error naming the file, the line and
/// the code when it is not one (or is not finite).
double dxf_number(const std::string& path, const DxfGroup& g);

/// A group's value as a whole number (flags, counts); throws std::runtime_error naming the
/// file, the line and the code when it is not an integer from -2^31 to 2^31 - 1.
int dxf_integer(const std::string& path, const DxfGroup& g);

}  // namespace drape

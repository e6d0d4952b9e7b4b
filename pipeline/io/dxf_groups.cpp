#include "pipeline/io/dxf_groups.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace drape {

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

}  // namespace

std::vector<DxfGroup> read_dxf_groups(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": cannot open the DXF file");
  std::ostringstream s;
  s << file.rdbuf();
  std::istringstream in(s.str());
  std::vector<DxfGroup> groups;
  std::string code, value;
  int line = 1;
  while (std::getline(in, code) && std::getline(in, value)) {
    // (the trimmed text outlives the parse: strtol's end points into it)
    const std::string number = trim(code);
    char* end = nullptr;
    const long c = std::strtol(number.c_str(), &end, 10);
    if (number.empty() || end != number.c_str() + number.size() || c < -5 || c > 1071)
      throw std::runtime_error(path + ": line " + std::to_string(line) +
                               ": not a DXF file (a group code is not a number from -5 to 1071: '" +
                               number.substr(0, 40) + "')");
    groups.push_back({static_cast<int>(c), trim(value), line});
    line += 2;
  }
  return groups;
}

double dxf_number(const std::string& path, const DxfGroup& g) {
  char* end = nullptr;
  const double x = std::strtod(g.value.c_str(), &end);
  if (g.value.empty() || end != g.value.c_str() + g.value.size() || !std::isfinite(x))
    throw std::runtime_error(path + ": line " + std::to_string(g.line + 1) + ": group " + std::to_string(g.code) +
                             " is '" + g.value.substr(0, 40) + "'; expected a finite number");
  return x;
}

int dxf_integer(const std::string& path, const DxfGroup& g) {
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(g.value.c_str(), &end, 10);
  if (g.value.empty() || end != g.value.c_str() + g.value.size() || errno == ERANGE || x < -2147483648LL || x > 2147483647LL)
    throw std::runtime_error(path + ": line " + std::to_string(g.line + 1) + ": group " + std::to_string(g.code) +
                             " is '" + g.value.substr(0, 40) + "'; expected a whole number");
  return static_cast<int>(x);
}

}  // namespace drape

// Small helpers of the package's tests.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

namespace reactive_grasp_ros {
namespace test {

/// The whole file ("" if it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace test
}  // namespace reactive_grasp_ros

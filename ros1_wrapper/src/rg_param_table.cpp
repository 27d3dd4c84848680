// rg_param_table: writes the files generated from the parameter tables (parameters.h):
//   rg_param_table --write <package dir>   config/controller.yaml and cfg/core_params.py
//   rg_param_table --yaml | --cfg          one of them on stdout
// test_parameters fails when the committed files differ from what this writes.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "reactive_grasp_ros/parameters.h"

int main(int argc, char** argv) {
  using namespace reactive_grasp_ros;
  if (argc == 2 && std::strcmp(argv[1], "--yaml") == 0) {
    std::fputs(generate_controller_yaml().c_str(), stdout);
    return 0;
  }
  if (argc == 2 && std::strcmp(argv[1], "--cfg") == 0) {
    std::fputs(generate_core_params_py().c_str(), stdout);
    return 0;
  }
  if (argc == 3 && std::strcmp(argv[1], "--write") == 0) {
    const std::string dir = argv[2];
    for (const auto& f : {std::make_pair(dir + "/config/controller.yaml", generate_controller_yaml()),
                          std::make_pair(dir + "/cfg/core_params.py", generate_core_params_py())}) {
      std::ofstream out(f.first);
      out << f.second;
      if (!out) {
        std::fprintf(stderr, "rg_param_table: cannot write %s\n", f.first.c_str());
        return 1;
      }
      std::printf("wrote %s\n", f.first.c_str());
    }
    return 0;
  }
  std::fprintf(stderr, "usage: rg_param_table --write <package dir> | --yaml | --cfg\n");
  return 2;
}

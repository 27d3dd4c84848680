# An existing C++ cell's view of reactive_grasp: an installed package found with
# find_package (set CMAKE_PREFIX_PATH to the install prefix). Built and run by the top-level
# project's ctest (consumer.*), after `cmake --install` into <build>/test-install.
cmake_minimum_required(VERSION 3.16)
project(rg_consumer LANGUAGES C CXX)

find_package(reactive_grasp REQUIRED)
message(STATUS "reactive_grasp ${reactive_grasp_VERSION} (ABI ${reactive_grasp_ABI_VERSION}) from ${reactive_grasp_DIR}")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# The shared library (runs through the SONAME link libreactive_grasp.so.<ABI> of the install).
add_executable(rg_consumer main.cpp)
target_compile_options(rg_consumer PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(rg_consumer PRIVATE reactive_grasp::reactive_grasp)

# The static library (no run-time dependency on libreactive_grasp.so).
add_executable(rg_consumer_static main.cpp)
target_compile_options(rg_consumer_static PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(rg_consumer_static PRIVATE reactive_grasp::reactive_grasp_static)

# A C program through pkg-config (reactive_grasp.pc), for non-CMake builds.
find_package(PkgConfig REQUIRED)
pkg_check_modules(RG_PC REQUIRED IMPORTED_TARGET reactive_grasp)
add_executable(rg_consumer_c main.c)
set_target_properties(rg_consumer_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                               BUILD_RPATH "${RG_PC_LIBDIR}")
target_compile_options(rg_consumer_c PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(rg_consumer_c PRIVATE PkgConfig::RG_PC)

# The README's C++ example, as a user copies it (cmake/ConsumerConfigure.cmake extracts it).
if(RG_README_SNIPPET)
  add_executable(rg_readme_snippet "${RG_README_SNIPPET}")
  target_compile_options(rg_readme_snippet PRIVATE -Wall -Wextra -Werror -pedantic)
  target_link_libraries(rg_readme_snippet PRIVATE reactive_grasp::reactive_grasp)
endif()

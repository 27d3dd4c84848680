# C/C++ tests of the C ABI (include/reactive_grasp.h), run by ctest.
#
# Included by the top-level CMakeLists.txt when RG_BUILD_TESTS is ON (after enable_testing()),
# which defines the IMPORTED targets reactive_grasp::reactive_grasp (shared) and
# reactive_grasp::reactive_grasp_static, and adds -fsanitize=address,undefined to every C/C++
# target when RG_SANITIZE is ON.
#
# Needs (Debian 12): g++ libgtest-dev liburdfdom-dev nlohmann-json3-dev, and cargo for the `rgc`
# simulator that the closed-loop test compares against.

if(NOT TARGET reactive_grasp::reactive_grasp)
  message(FATAL_ERROR "tests/: the target reactive_grasp::reactive_grasp is not defined (configure from the top level)")
endif()

find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(urdfdom REQUIRED)
include(GoogleTest)

# Reference data vendored in the repository (reference/README.md says where each file comes
# from): the Pinocchio kinematics cases and the Franka limit table in reference/, the Panda URDF
# in the ROS package (ros1_wrapper/urdf/, one copy for both).
set(RG_REFERENCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../reference")
set(RG_PANDA_URDF "${CMAKE_CURRENT_SOURCE_DIR}/../ros1_wrapper/urdf/panda.urdf")
foreach(_f "${RG_REFERENCE_DIR}/panda_kinematics_pinocchio.json" "${RG_REFERENCE_DIR}/franka_limits.md" "${RG_PANDA_URDF}")
  if(NOT EXISTS "${_f}")
    message(FATAL_ERROR "tests/: ${_f} not found (it is part of the repository)")
  endif()
endforeach()

set(RG_HEADER "${CMAKE_CURRENT_SOURCE_DIR}/../include/reactive_grasp.h")
set(_rg_strict_c -Wall -Wextra -Werror -pedantic)
set(_rg_strict_cxx -Wall -Wextra -Werror -pedantic)
# The header must be warning-clean itself: these targets include it with -I, not as a system
# header (-isystem, what CMake gives an IMPORTED target's include directory by default, hides
# its warnings). Set per target (NO_SYSTEM_FROM_IMPORTED) so that gtest, urdfdom and nlohmann
# stay system headers elsewhere.

# ---------------------------------------------------------------------------------------
# 1. The header from C99 (every exported function called once), C11 and C++17.

add_executable(rg_c99_header c99_header.c)
target_link_libraries(rg_c99_header PRIVATE reactive_grasp::reactive_grasp m)
set_target_properties(rg_c99_header PROPERTIES NO_SYSTEM_FROM_IMPORTED ON C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(rg_c99_header PRIVATE ${_rg_strict_c})
add_test(NAME c99_header_calls_every_function COMMAND rg_c99_header)

if(TARGET reactive_grasp::reactive_grasp_static)
  # The same program against the static library (its link interface must be complete).
  add_executable(rg_c99_header_static c99_header.c)
  target_link_libraries(rg_c99_header_static PRIVATE reactive_grasp::reactive_grasp_static m)
  set_target_properties(rg_c99_header_static PROPERTIES NO_SYSTEM_FROM_IMPORTED ON C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(rg_c99_header_static PRIVATE ${_rg_strict_c})
  add_test(NAME c99_header_calls_every_function_static_library COMMAND rg_c99_header_static)
endif()

add_executable(rg_header_c11 header_c11.c)
target_link_libraries(rg_header_c11 PRIVATE reactive_grasp::reactive_grasp)
set_target_properties(rg_header_c11 PROPERTIES NO_SYSTEM_FROM_IMPORTED ON C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(rg_header_c11 PRIVATE ${_rg_strict_c})
add_test(NAME header_compiles_as_c11 COMMAND rg_header_c11)

add_executable(rg_header_cxx17 header_cxx17.cpp)
target_link_libraries(rg_header_cxx17 PRIVATE reactive_grasp::reactive_grasp)
set_target_properties(rg_header_cxx17 PROPERTIES NO_SYSTEM_FROM_IMPORTED ON CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(rg_header_cxx17 PRIVATE ${_rg_strict_cxx})
add_test(NAME header_compiles_as_cxx17 COMMAND rg_header_cxx17)

# ---------------------------------------------------------------------------------------
# 2-6. gtest suites.

# The `rgc` simulator binary, built with cargo (release) into the same CARGO_TARGET_DIR as the
# library (cmake/ReactiveGraspCargo.cmake's REACTIVE_GRASP_CARGO_TARGET_DIR): built only with the tests.
find_program(RG_CARGO_EXECUTABLE cargo HINTS "$ENV{CARGO_HOME}/bin" "$ENV{HOME}/.cargo/bin" REQUIRED)
set(_rg_cargo_target_dir "${REACTIVE_GRASP_CARGO_TARGET_DIR}")
get_filename_component(_rg_workspace "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
set(RG_RGC_EXECUTABLE "${_rg_cargo_target_dir}/release/rgc")
add_custom_target(rg_rgc ALL
  COMMAND ${CMAKE_COMMAND} -E env CARGO_TARGET_DIR=${_rg_cargo_target_dir}
          ${RG_CARGO_EXECUTABLE} build --release --locked -p rgc --bin rgc
  WORKING_DIRECTORY "${_rg_workspace}"
  BYPRODUCTS "${RG_RGC_EXECUTABLE}"
  COMMENT "cargo build --release -p rgc (the Rust closed-loop simulator)"
  USES_TERMINAL VERBATIM)
if(TARGET reactive_grasp_cargo)
  add_dependencies(rg_rgc reactive_grasp_cargo)  # one cargo at a time
endif()

function(rg_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE reactive_grasp::reactive_grasp GTest::gtest GTest::gtest_main ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    RG_REFERENCE_DIR="${RG_REFERENCE_DIR}"
    RG_PANDA_URDF="${RG_PANDA_URDF}"
    RG_RGC_EXECUTABLE="${RG_RGC_EXECUTABLE}"
    RG_HEADER_PATH="${RG_HEADER}"
    RG_C99_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/c99_header.c")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

rg_gtest(rg_test_api_misuse SOURCES test_api_misuse.cpp)
rg_gtest(rg_test_config_table SOURCES test_config_table.cpp)
rg_gtest(rg_test_pick_phases SOURCES test_pick_phases.cpp)
rg_gtest(rg_test_kinematics SOURCES test_kinematics.cpp
         LIBRARIES nlohmann_json::nlohmann_json urdfdom::urdfdom_model)
rg_gtest(rg_test_urdf_model SOURCES test_urdf_model.cpp LIBRARIES urdfdom::urdfdom_model)
rg_gtest(rg_test_closed_loop SOURCES test_closed_loop.cpp LIBRARIES nlohmann_json::nlohmann_json)
add_dependencies(rg_test_closed_loop rg_rgc)

# ---------------------------------------------------------------------------------------
# 7. The fuzz harness of the C ABI (fuzz_abi.cpp): a fixed seed and a fixed number of hostile
# calls per thread (3 x 100000 calls: under a second in build/, a few seconds in build-sanitize/
# under ASan + UBSan).
# More: build/tests/rg_fuzz_abi --seed N --iterations N --threads N.
find_package(Threads REQUIRED)
add_executable(rg_fuzz_abi fuzz_abi.cpp)
target_link_libraries(rg_fuzz_abi PRIVATE reactive_grasp::reactive_grasp Threads::Threads)
set_target_properties(rg_fuzz_abi PROPERTIES NO_SYSTEM_FROM_IMPORTED ON CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(rg_fuzz_abi PRIVATE ${_rg_strict_cxx})
add_test(NAME fuzz_abi_hostile_calls_seed_1 COMMAND rg_fuzz_abi --seed 1 --iterations 100000 --threads 3)
set_tests_properties(fuzz_abi_hostile_calls_seed_1 PROPERTIES TIMEOUT 600)

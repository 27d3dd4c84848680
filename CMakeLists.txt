# Plain-CMake build and package of the reactive_grasp C ABI (no catkin):
#
#   cmake -S . -B build && cmake --build build -j2 && cmake --install build --prefix /usr/local
#
# builds only the library (cargo builds the C ABI crate and nothing else); then, in a C++
# project: find_package(reactive_grasp REQUIRED) and
# target_link_libraries(cell PRIVATE reactive_grasp::reactive_grasp)   (or ..._static).
# The tests (with the simulator they compare against) and the benchmarks are off unless asked
# for: -DBUILD_TESTING=ON (or -DRG_BUILD_TESTS=ON; never when this project is a subdirectory of
# another), then ctest --test-dir build; -DRG_BUILD_BENCHMARKS=ON.
#
# The Rust core is built by cargo (cmake/ReactiveGraspCargo.cmake): profile dev for
# CMAKE_BUILD_TYPE=Debug, release otherwise (RG_CARGO_PROFILE overrides), in the workspace's own
# target/ (or $CARGO_TARGET_DIR; RG_CARGO_TARGET_DIR overrides), shared with `cargo build` and
# the ROS package. The version is <ABI>.<minor>.<patch> (cmake/ReactiveGraspVersion.cmake): the
# file libreactive_grasp.so.<version>, its SONAME libreactive_grasp.so.<ABI> and the package's
# version follow the ABI version of the header. The committed header include/reactive_grasp.h is
# regenerated only by `cargo run -p rg-header -- --write`.
cmake_minimum_required(VERSION 3.16)
include("${CMAKE_CURRENT_LIST_DIR}/cmake/ReactiveGraspVersion.cmake")
reactive_grasp_read_version("${CMAKE_CURRENT_LIST_DIR}")
project(reactive_grasp VERSION ${REACTIVE_GRASP_VERSION} LANGUAGES C CXX
        DESCRIPTION "Reactive grasp controller for moving objects: real-time core with a C ABI")

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(rg_top_level ON)
else()
  set(rg_top_level OFF)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND rg_top_level)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Debug builds the Rust core with cargo's dev profile)" FORCE)
endif()

# Tests follow the CTest convention (BUILD_TESTING), off by default here: building the library
# for a C++ cell builds the library. A parent project's BUILD_TESTING does not turn them on.
option(BUILD_TESTING "Build the tests (the CTest convention; off by default)" OFF)
if(rg_top_level AND BUILD_TESTING)
  set(rg_tests_default ON)
else()
  set(rg_tests_default OFF)
endif()
option(RG_BUILD_TESTS "Build the C/C++ tests (tests/, the header checks, the closed-loop test with the Rust simulator) and the install-and-consume test" ${rg_tests_default})
option(RG_BUILD_BENCHMARKS "Build the C/C++ benchmarks (bench/)" OFF)
option(RG_SANITIZE "Build the C/C++ targets with AddressSanitizer and UBSan (the Rust code is not instrumented)" OFF)
set(RG_CARGO_PROFILE "" CACHE STRING "cargo profile for the Rust core (empty: dev for Debug, release otherwise)")
set(RG_CARGO_TARGET_DIR "" CACHE PATH
    "CARGO_TARGET_DIR of the cargo builds (empty: $CARGO_TARGET_DIR, else the workspace's target/, shared with cargo and the ROS package)")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include("${PROJECT_SOURCE_DIR}/cmake/ReactiveGraspCargo.cmake")
reactive_grasp_cargo_build(ROOT "${PROJECT_SOURCE_DIR}" TARGET_DIR "${RG_CARGO_TARGET_DIR}")
message(STATUS "reactive_grasp ${REACTIVE_GRASP_VERSION}: ${REACTIVE_GRASP_SHARED_REALNAME} "
               "(SONAME ${REACTIVE_GRASP_SONAME}), cargo output in ${REACTIVE_GRASP_CARGO_TARGET_DIR}; "
               "tests ${RG_BUILD_TESTS}, benchmarks ${RG_BUILD_BENCHMARKS}")

# Sanitizers: every C/C++ target created after this point (tests, benchmarks, header checks)
# is compiled and linked with ASan + UBSan. The Rust library itself is built by cargo as
# usual and is NOT instrumented: memory errors inside it are not caught, only those of the
# C/C++ callers (including misuse of the ABI's buffers from the C/C++ side).
if(RG_SANITIZE)
  set(RG_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_options(${RG_SANITIZER_FLAGS})
  add_link_options(${RG_SANITIZER_FLAGS})
endif()

# ---------------------------------------------------------------------------------------
# Install: the shared library with its SONAME chain, the static library, both headers, a
# CMake package and a pkg-config file.
set(rg_libdir "${CMAKE_INSTALL_LIBDIR}")
set(rg_cmakedir "${CMAKE_INSTALL_LIBDIR}/cmake/reactive_grasp")
install(FILES "${REACTIVE_GRASP_STAGING_DIR}/${REACTIVE_GRASP_SHARED_REALNAME}"
        DESTINATION "${rg_libdir}"
        PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
# Symbolic links are installed as links: libreactive_grasp.so -> .so.<ABI> -> .so.<version>.
install(FILES "${REACTIVE_GRASP_STAGING_DIR}/${REACTIVE_GRASP_SONAME}"
              "${REACTIVE_GRASP_STAGING_DIR}/libreactive_grasp.so"
              "${REACTIVE_GRASP_STAGING_DIR}/libreactive_grasp.a"
        DESTINATION "${rg_libdir}")
install(FILES include/reactive_grasp.h include/reactive_grasp.hpp include/reactive_grasp_urdf.hpp DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

list(TRANSFORM REACTIVE_GRASP_NATIVE_STATIC_LIBS PREPEND "-l" OUTPUT_VARIABLE rg_pc_libs)
string(JOIN " " rg_pc_private_libs ${rg_pc_libs} -lpthread)
configure_package_config_file(cmake/reactive_graspConfig.cmake.in
  "${PROJECT_BINARY_DIR}/package/reactive_graspConfig.cmake"
  INSTALL_DESTINATION "${rg_cmakedir}"
  PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/package/reactive_graspConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/package/reactive_graspConfig.cmake"
              "${PROJECT_BINARY_DIR}/package/reactive_graspConfigVersion.cmake"
        DESTINATION "${rg_cmakedir}")

# pkg-config: relocatable (prefix relative to the .pc file) when the install dirs are relative.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(rg_pc_prefix "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH rg_pc_up "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
  string(REGEX REPLACE "/$" "" rg_pc_up "${rg_pc_up}")
  set(rg_pc_prefix "\${pcfiledir}/${rg_pc_up}")
endif()
configure_file(cmake/reactive_grasp.pc.in "${PROJECT_BINARY_DIR}/package/reactive_grasp.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/package/reactive_grasp.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

# ---------------------------------------------------------------------------------------
# Tests and benchmarks.
if(RG_BUILD_TESTS)
  enable_testing()
  # Compile checks of the public headers under strict flags: reactive_grasp.h as C99 and C11,
  # reactive_grasp.hpp as C++17 with and without the Eigen overloads; rg_hpp_check also runs
  # (a ctest) to exercise the wrapper's error, Result and clearance-callback paths.
  set(RG_STRICT_WARNINGS -Wall -Wextra -Werror -pedantic)
  find_package(Eigen3 3.3 QUIET NO_MODULE)
  foreach(std 99 11)
    add_library(rg_header_check_c${std} OBJECT cmake/header_check/check_c.c)
    set_target_properties(rg_header_check_c${std} PROPERTIES C_STANDARD ${std} C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
    target_compile_options(rg_header_check_c${std} PRIVATE ${RG_STRICT_WARNINGS})
    target_include_directories(rg_header_check_c${std} PRIVATE "${REACTIVE_GRASP_INCLUDE_DIR}")
    add_dependencies(rg_header_check_c${std} reactive_grasp_cargo)
  endforeach()
  add_library(rg_header_check_no_eigen OBJECT cmake/header_check/check_no_eigen.cpp)
  set_target_properties(rg_header_check_no_eigen PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(rg_header_check_no_eigen PRIVATE ${RG_STRICT_WARNINGS})
  target_include_directories(rg_header_check_no_eigen PRIVATE "${REACTIVE_GRASP_INCLUDE_DIR}")
  add_dependencies(rg_header_check_no_eigen reactive_grasp_cargo)
  add_executable(rg_hpp_check cmake/header_check/check_hpp.cpp)
  set_target_properties(rg_hpp_check PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(rg_hpp_check PRIVATE ${RG_STRICT_WARNINGS})
  target_link_libraries(rg_hpp_check PRIVATE reactive_grasp::reactive_grasp)
  # Imported targets' include directories are -isystem, which silences warnings in our headers:
  # here they must be plain -I (Eigen's stay system).
  set_target_properties(rg_hpp_check PROPERTIES NO_SYSTEM_FROM_IMPORTED ON)
  if(TARGET Eigen3::Eigen)
    get_target_property(rg_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
    target_include_directories(rg_hpp_check SYSTEM PRIVATE ${rg_eigen_include})
    target_compile_definitions(rg_hpp_check PRIVATE RG_EXPECT_EIGEN=1)
  else()
    message(STATUS "Eigen3 not found: the Eigen overloads of reactive_grasp.hpp are not compile-checked")
  endif()

  add_test(NAME hpp_wrapper COMMAND rg_hpp_check)
  if(EXISTS "${PROJECT_SOURCE_DIR}/tests/CMakeLists.txt")
    add_subdirectory(tests)
  endif()

  # Install into a scratch prefix, then configure, build and run tests/consumer against it
  # (find_package for the shared and the static target, pkg-config for a C program).
  set(rg_consumer_prefix "${PROJECT_BINARY_DIR}/test-install")
  set(rg_consumer_build "${PROJECT_BINARY_DIR}/consumer-build")
  set(rg_consumer_flags "")
  if(RG_SANITIZE)
    string(JOIN " " rg_consumer_flags ${RG_SANITIZER_FLAGS})
  endif()
  add_test(NAME consumer.install
           COMMAND "${CMAKE_COMMAND}" "-DBINARY_DIR=${PROJECT_BINARY_DIR}" "-DPREFIX=${rg_consumer_prefix}"
                   "-DLIBDIR=${CMAKE_INSTALL_LIBDIR}" "-DREALNAME=${REACTIVE_GRASP_SHARED_REALNAME}"
                   "-DSONAME=${REACTIVE_GRASP_SONAME}" "-DVERSION=${PROJECT_VERSION}"
                   -P "${PROJECT_SOURCE_DIR}/cmake/ConsumerInstall.cmake")
  set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP rg_installed)
  add_test(NAME consumer.configure
           COMMAND "${CMAKE_COMMAND}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}/tests/consumer" "-DBUILD_DIR=${rg_consumer_build}"
                   "-DPREFIX=${rg_consumer_prefix}" "-DGENERATOR=${CMAKE_GENERATOR}" "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}"
                   "-DFLAGS=${rg_consumer_flags}" "-DREADME=${PROJECT_SOURCE_DIR}/README.md"
                   -P "${PROJECT_SOURCE_DIR}/cmake/ConsumerConfigure.cmake")
  set_tests_properties(consumer.configure PROPERTIES FIXTURES_REQUIRED rg_installed FIXTURES_SETUP rg_consumer_configured)
  add_test(NAME consumer.build COMMAND "${CMAKE_COMMAND}" --build "${rg_consumer_build}" -j2)
  set_tests_properties(consumer.build PROPERTIES FIXTURES_REQUIRED "rg_installed;rg_consumer_configured"
                                                 FIXTURES_SETUP rg_consumer_built)
  foreach(exe IN ITEMS rg_consumer rg_consumer_static rg_consumer_c rg_readme_snippet)
    add_test(NAME consumer.run.${exe} COMMAND "${rg_consumer_build}/${exe}")
    set_tests_properties(consumer.run.${exe} PROPERTIES
      FIXTURES_REQUIRED "rg_installed;rg_consumer_configured;rg_consumer_built")
  endforeach()
  # The README's example says what it did: the library's version, the target, the planner's first
  # cycle and the stream's first sample.
  set_tests_properties(consumer.run.rg_readme_snippet PROPERTIES PASS_REGULAR_EXPRESSION
    "reactive_grasp ABI [0-9]+.*target .*phase .*distance .*first 1 kHz sample"
    FAIL_REGULAR_EXPRESSION "terminate|rror|failed")
endif()

if(RG_BUILD_BENCHMARKS AND EXISTS "${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()

# Google Benchmark: forward kinematics + 6×7 Jacobian through the C ABI beside KDL's (chain
# built from the same panda.urdf), and the cost of crossing the ABI.
#   cmake -S . -B build -DRG_BUILD_BENCHMARKS=ON && cmake --build build --target rg_bench_fk -j2
#   ./build/bench/rg_bench_fk
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# Debian's kdl_parser CMake config pulls in urdf -> pluginlib -> ament (and its Python); the
# library and its header are all this benchmark needs.
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)

add_executable(rg_bench_fk fk_vs_kdl.cpp)
target_compile_features(rg_bench_fk PRIVATE cxx_std_17)
target_compile_options(rg_bench_fk PRIVATE -O2 -Wall -Wextra)
target_include_directories(rg_bench_fk PRIVATE ${KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(rg_bench_fk PRIVATE reactive_grasp::reactive_grasp benchmark::benchmark ${KDL_PARSER_LIBRARY}
                                          ${orocos_kdl_LIBRARIES} Eigen3::Eigen)
target_compile_definitions(rg_bench_fk PRIVATE RG_PANDA_URDF="${PROJECT_SOURCE_DIR}/ros1_wrapper/urdf/panda.urdf")

# The same comparison against Pinocchio, built only where Pinocchio is found: PyPI's `pin` wheel
# carries its headers, libraries and CMake files in site-packages/cmeel.prefix, e.g.
#   python3 -m venv /tmp/pin && /tmp/pin/bin/pip install pin
#   cmake -S . -B build -DRG_BUILD_BENCHMARKS=ON \
#     -DCMAKE_PREFIX_PATH=/tmp/pin/lib/python3.11/site-packages/cmeel.prefix
#   cmake --build build --target rg_bench_fk_pinocchio -j2 && ./build/bench/rg_bench_fk_pinocchio
find_package(pinocchio QUIET)
if(pinocchio_FOUND)
  add_executable(rg_bench_fk_pinocchio fk_vs_pinocchio.cpp)
  target_compile_features(rg_bench_fk_pinocchio PRIVATE cxx_std_17)
  target_compile_options(rg_bench_fk_pinocchio PRIVATE -O2 -Wall -Wextra)
  # Pinocchio's variants need more than Boost.MPL's default of 20 list entries.
  target_compile_definitions(rg_bench_fk_pinocchio PRIVATE RG_PANDA_URDF="${PROJECT_SOURCE_DIR}/ros1_wrapper/urdf/panda.urdf"
                                                           BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_MPL_LIMIT_LIST_SIZE=30 NDEBUG)
  target_link_libraries(rg_bench_fk_pinocchio PRIVATE reactive_grasp::reactive_grasp benchmark::benchmark pinocchio::pinocchio)
  message(STATUS "reactive_grasp: Pinocchio ${pinocchio_VERSION} found, building rg_bench_fk_pinocchio")
else()
  message(STATUS "reactive_grasp: Pinocchio not found (CMAKE_PREFIX_PATH), rg_bench_fk_pinocchio not built")
endif()

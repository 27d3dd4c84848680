# Google Benchmark: forward kinematics + 6×7 Jacobian through the C ABI beside KDL's (chain
# built from the same panda.urdf), and the cost of crossing the ABI.
#   cmake -S . -B build -DRG_BUILD_BENCHMARKS=ON && cmake --build build --target rg_bench_fk -j2
#   ./build/bench/rg_bench_fk
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(kdl_parser REQUIRED)

add_executable(rg_bench_fk fk_vs_kdl.cpp)
target_compile_features(rg_bench_fk PRIVATE cxx_std_17)
target_compile_options(rg_bench_fk PRIVATE -O2 -Wall -Wextra)
target_include_directories(rg_bench_fk PRIVATE ${kdl_parser_INCLUDE_DIRS} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(rg_bench_fk PRIVATE reactive_grasp::reactive_grasp benchmark::benchmark ${kdl_parser_LIBRARIES} ${orocos_kdl_LIBRARIES})
get_filename_component(RG_REFERENCE_DIR "${PROJECT_SOURCE_DIR}/../shared/reference" ABSOLUTE)
target_compile_definitions(rg_bench_fk PRIVATE RG_PANDA_URDF="${RG_REFERENCE_DIR}/panda.urdf")

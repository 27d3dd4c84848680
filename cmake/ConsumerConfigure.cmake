# ctest step "consumer.configure": configures tests/consumer from scratch against an installed
# prefix, as an existing C++ cell would (find_package with CMAKE_PREFIX_PATH).
# cmake -DSOURCE_DIR=... -DBUILD_DIR=... -DPREFIX=... [-DGENERATOR=...] [-DBUILD_TYPE=...]
#       [-DFLAGS="-fsanitize=..."] [-DREADME=<README.md>] -P ConsumerConfigure.cmake
# With README, the first ```cpp block of that file is built too (rg_readme_snippet): the C++ example
# a user copies from the README must compile and run against the installed package.
file(REMOVE_RECURSE "${BUILD_DIR}")
set(args -S "${SOURCE_DIR}" -B "${BUILD_DIR}" "-DCMAKE_PREFIX_PATH=${PREFIX}")
if(GENERATOR)
  list(APPEND args -G "${GENERATOR}")
endif()
if(BUILD_TYPE)
  list(APPEND args "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}")
endif()
if(FLAGS)
  list(APPEND args "-DCMAKE_C_FLAGS=${FLAGS}" "-DCMAKE_CXX_FLAGS=${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}")
endif()
if(README)
  file(READ "${README}" readme)
  if(NOT readme MATCHES "```cpp\n(.*)")
    message(FATAL_ERROR "${README} has no ```cpp block")
  endif()
  string(FIND "${CMAKE_MATCH_1}" "```" end)
  string(SUBSTRING "${CMAKE_MATCH_1}" 0 ${end} snippet)
  file(WRITE "${BUILD_DIR}-readme/readme_snippet.cpp" "${snippet}")
  list(APPEND args "-DRG_README_SNIPPET=${BUILD_DIR}-readme/readme_snippet.cpp")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" ${args} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring ${SOURCE_DIR} against ${PREFIX} failed (${rc})")
endif()

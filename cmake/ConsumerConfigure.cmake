# ctest step "consumer.configure": configures tests/consumer from scratch against an installed
# prefix, as an existing C++ cell would (find_package with CMAKE_PREFIX_PATH).
# cmake -DSOURCE_DIR=... -DBUILD_DIR=... -DPREFIX=... [-DGENERATOR=...] [-DBUILD_TYPE=...]
#       [-DFLAGS="-fsanitize=..."] -P ConsumerConfigure.cmake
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
execute_process(COMMAND "${CMAKE_COMMAND}" ${args} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring ${SOURCE_DIR} against ${PREFIX} failed (${rc})")
endif()

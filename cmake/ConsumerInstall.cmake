# ctest step "consumer.install": installs the build tree BINARY_DIR into a fresh PREFIX and
# checks the installed layout (SONAME symlink chain, headers, CMake package, pkg-config file) and
# that the file name, the SONAME and the package versions tell one story: lib<name>.so.<VERSION>,
# SONAME lib<name>.so.<major of VERSION>, CMake package and pkg-config version VERSION.
# cmake -DBINARY_DIR=... -DPREFIX=... -DLIBDIR=lib -DREALNAME=... -DSONAME=... -DVERSION=...
#       -P ConsumerInstall.cmake
foreach(v BINARY_DIR PREFIX LIBDIR REALNAME SONAME VERSION)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "ConsumerInstall.cmake: -D${v}= is required")
  endif()
endforeach()
string(REGEX MATCH "^[0-9]+" major "${VERSION}")
if(NOT REALNAME MATCHES "\\.so\\.${VERSION}$" OR NOT SONAME MATCHES "\\.so\\.${major}$"
   OR NOT REALNAME MATCHES "^${SONAME}\\.")
  message(FATAL_ERROR "file ${REALNAME}, SONAME ${SONAME} and version ${VERSION} disagree")
endif()
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BINARY_DIR}" --prefix "${PREFIX}"
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BINARY_DIR} --prefix ${PREFIX} failed (${rc})")
endif()

set(lib "${PREFIX}/${LIBDIR}")
# libreactive_grasp.so -> SONAME -> REALNAME (a regular file).
foreach(pair "libreactive_grasp.so=${SONAME}" "${SONAME}=${REALNAME}")
  string(REPLACE "=" ";" pair "${pair}")
  list(GET pair 0 link)
  list(GET pair 1 expected)
  if(NOT IS_SYMLINK "${lib}/${link}")
    message(FATAL_ERROR "${lib}/${link} is not a symbolic link")
  endif()
  file(READ_SYMLINK "${lib}/${link}" target)
  if(NOT target STREQUAL expected)
    message(FATAL_ERROR "${lib}/${link} -> ${target}, expected -> ${expected}")
  endif()
endforeach()
if(IS_SYMLINK "${lib}/${REALNAME}" OR NOT EXISTS "${lib}/${REALNAME}")
  message(FATAL_ERROR "${lib}/${REALNAME} is not a regular file")
endif()
foreach(f "${lib}/libreactive_grasp.a" "${PREFIX}/include/reactive_grasp.h" "${PREFIX}/include/reactive_grasp.hpp"
          "${PREFIX}/include/reactive_grasp_urdf.hpp"
          "${lib}/cmake/reactive_grasp/reactive_graspConfig.cmake"
          "${lib}/cmake/reactive_grasp/reactive_graspConfigVersion.cmake" "${lib}/pkgconfig/reactive_grasp.pc")
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# The SONAME recorded in the installed library.
find_program(READELF readelf)
if(READELF)
  execute_process(COMMAND "${READELF}" -d "${lib}/${REALNAME}" OUTPUT_VARIABLE dyn RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT dyn MATCHES "Library soname: \\[${SONAME}\\]")
    message(FATAL_ERROR "${lib}/${REALNAME} does not have SONAME ${SONAME}:\n${dyn}")
  endif()
endif()
# The versions the package managers see.
file(STRINGS "${lib}/pkgconfig/reactive_grasp.pc" pc_version REGEX "^Version: ")
if(NOT pc_version STREQUAL "Version: ${VERSION}")
  message(FATAL_ERROR "reactive_grasp.pc says '${pc_version}', expected 'Version: ${VERSION}'")
endif()
file(STRINGS "${lib}/cmake/reactive_grasp/reactive_graspConfigVersion.cmake" cmake_version
     REGEX "^set\\(PACKAGE_VERSION \"")
if(NOT cmake_version STREQUAL "set(PACKAGE_VERSION \"${VERSION}\")")
  message(FATAL_ERROR "reactive_graspConfigVersion.cmake says '${cmake_version}', expected version ${VERSION}")
endif()
message(STATUS "installed into ${PREFIX}: ${REALNAME} (SONAME ${SONAME}, version ${VERSION}) with links, .a, headers, CMake package, .pc")

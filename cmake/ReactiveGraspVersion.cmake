# The C library's version, read from the repository (no CMake project needed: the top-level
# CMakeLists.txt includes this before project() to take its VERSION from it).
#
#   reactive_grasp_read_version(<repository root>)
#
# sets in the caller's scope
#   REACTIVE_GRASP_ABI_VERSION   RG_ABI_VERSION of the committed, generated header include/reactive_grasp.h
#   REACTIVE_GRASP_VERSION       <ABI>.<minor>.<patch>: the major is the ABI version, minor and patch those of
#                                the workspace version (Cargo.toml workspace.package.version)
# so that the installed file libreactive_grasp.so.<ABI>.<minor>.<patch>, its SONAME libreactive_grasp.so.<ABI>
# and the package version (CMake's SameMajorVersion, pkg-config's Version) agree: a new ABI is a new major
# version, found by no find_package(reactive_grasp <old major>). The ABI version is defined once, in the Rust
# source the header is generated from; everything here follows it.
include_guard(GLOBAL)

function(reactive_grasp_read_version root)
  set(header "${root}/include/reactive_grasp.h")
  file(STRINGS "${header}" abi_line REGEX "^#define RG_ABI_VERSION [0-9]+")
  if(NOT abi_line MATCHES "RG_ABI_VERSION ([0-9]+)")
    message(FATAL_ERROR "reactive_grasp: no '#define RG_ABI_VERSION <n>' in ${header}")
  endif()
  set(abi "${CMAKE_MATCH_1}")
  file(READ "${root}/Cargo.toml" manifest)
  if(NOT manifest MATCHES "\\[workspace\\.package\\][^[]*version[ \t]*=[ \t]*\"[0-9]+\\.([0-9]+)\\.([0-9]+)\"")
    message(FATAL_ERROR "reactive_grasp: no workspace.package.version in ${root}/Cargo.toml")
  endif()
  set(REACTIVE_GRASP_ABI_VERSION "${abi}" PARENT_SCOPE)
  set(REACTIVE_GRASP_VERSION "${abi}.${CMAKE_MATCH_1}.${CMAKE_MATCH_2}" PARENT_SCOPE)
endfunction()

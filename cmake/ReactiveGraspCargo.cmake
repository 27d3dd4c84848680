# Builds the Rust core (crate `reactive_grasp`, rust-core/) with cargo and defines imported
# targets for its C ABI. Shared by the top-level CMakeLists.txt and by the ROS 1 catkin
# package (ros1_wrapper/), which include this file instead of copying it:
#
#   include(<repo>/cmake/ReactiveGraspCargo.cmake)
#   reactive_grasp_cargo_build(ROOT <repo>)
#   target_link_libraries(my_node PRIVATE reactive_grasp::reactive_grasp)
#
# reactive_grasp_cargo_build(
#   ROOT <dir>            repository root (the cargo workspace with Cargo.toml, Cargo.lock)
#   [PROFILE <name>]      cargo profile; default: RG_CARGO_PROFILE if set, else dev for
#                         CMAKE_BUILD_TYPE=Debug and release otherwise
#   [TARGET_DIR <dir>]    CARGO_TARGET_DIR; default ${CMAKE_BINARY_DIR}/cargo (so that a CMake
#                         build never fights over the developer's target/)
#   [STAGING_DIR <dir>]   where the libraries are staged with their SONAME links; default
#                         ${CMAKE_BINARY_DIR}/rust-lib
#   [UNLOCKED]            do not pass --locked to cargo)
#
# Defines (once per CMake project; a second call is a no-op):
#   reactive_grasp::reactive_grasp         SHARED IMPORTED, IMPORTED_SONAME libreactive_grasp.so.<ABI>
#   reactive_grasp::reactive_grasp_static  STATIC IMPORTED, with the native libraries a Rust
#                                          staticlib needs on Linux
#   reactive_grasp_cargo                   the custom target that runs cargo (in ALL)
# and sets in the caller's scope:
#   REACTIVE_GRASP_VERSION        crate version (workspace.package.version of Cargo.toml)
#   REACTIVE_GRASP_ABI_VERSION    RG_ABI_VERSION of rust-core/src/ffi.rs (the SONAME major)
#   REACTIVE_GRASP_SHARED_REALNAME   libreactive_grasp.so.<version>
#   REACTIVE_GRASP_SONAME            libreactive_grasp.so.<ABI>
#   REACTIVE_GRASP_STAGING_DIR       the staging directory (real file, SONAME link, dev link, .a)
#   REACTIVE_GRASP_INCLUDE_DIR       <ROOT>/include (the committed, cbindgen-generated header)
#   REACTIVE_GRASP_NATIVE_STATIC_LIBS   what the static library needs besides Threads
#
# The cargo step is a custom command whose OUTPUT is a stamp file and whose DEPENDS are the
# crate's sources, manifests, lock file, build.rs and cbindgen.toml: it reruns only when one of
# them changed, and cargo's own fingerprints keep an unneeded rerun cheap. build.rs regenerates
# <ROOT>/include/reactive_grasp.h in the source tree (it is committed; CI checks it is current).
#
# The Rust code is never built with sanitizers, whatever the C/C++ flags (see RG_SANITIZE).

include_guard(GLOBAL)

# What `cargo rustc -p reactive_grasp --release --lib -- --print native-static-libs` reports on
# x86_64 Linux (Debian 12, rustc 1.95): -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc. pthread comes
# through Threads::Threads and libc is implicit.
set(REACTIVE_GRASP_NATIVE_STATIC_LIBS gcc_s util rt m dl
    CACHE STRING "Native libraries linked after libreactive_grasp.a (cargo --print native-static-libs)")
mark_as_advanced(REACTIVE_GRASP_NATIVE_STATIC_LIBS)

function(reactive_grasp_cargo_build)
  cmake_parse_arguments(PARSE_ARGV 0 RGC "UNLOCKED" "ROOT;PROFILE;TARGET_DIR;STAGING_DIR" "")
  if(NOT RGC_ROOT)
    message(FATAL_ERROR "reactive_grasp_cargo_build: ROOT <repository root> is required")
  endif()
  get_filename_component(root "${RGC_ROOT}" ABSOLUTE)
  if(NOT EXISTS "${root}/rust-core/Cargo.toml")
    message(FATAL_ERROR "reactive_grasp_cargo_build: ${root} has no rust-core/Cargo.toml")
  endif()

  # Versions: the crate's (for the real file name) and the ABI's (for the SONAME).
  file(READ "${root}/Cargo.toml" manifest)
  if(NOT manifest MATCHES "\\[workspace\\.package\\][^[]*version[ \t]*=[ \t]*\"([0-9]+\\.[0-9]+\\.[0-9]+)\"")
    message(FATAL_ERROR "reactive_grasp_cargo_build: no workspace.package.version in ${root}/Cargo.toml")
  endif()
  set(version "${CMAKE_MATCH_1}")
  file(STRINGS "${root}/rust-core/src/ffi.rs" abi_line REGEX "^pub const RG_ABI_VERSION: u32 = [0-9]+;")
  if(NOT abi_line MATCHES "= ([0-9]+)")
    message(FATAL_ERROR "reactive_grasp_cargo_build: no RG_ABI_VERSION in rust-core/src/ffi.rs")
  endif()
  set(abi "${CMAKE_MATCH_1}")
  set(soname "libreactive_grasp.so.${abi}")
  set(realname "libreactive_grasp.so.${version}")

  set(include_dir "${root}/include")
  set(REACTIVE_GRASP_VERSION "${version}" PARENT_SCOPE)
  set(REACTIVE_GRASP_ABI_VERSION "${abi}" PARENT_SCOPE)
  set(REACTIVE_GRASP_SONAME "${soname}" PARENT_SCOPE)
  set(REACTIVE_GRASP_SHARED_REALNAME "${realname}" PARENT_SCOPE)
  set(REACTIVE_GRASP_INCLUDE_DIR "${include_dir}" PARENT_SCOPE)
  if(NOT RGC_STAGING_DIR)
    set(RGC_STAGING_DIR "${CMAKE_BINARY_DIR}/rust-lib")
  endif()
  set(REACTIVE_GRASP_STAGING_DIR "${RGC_STAGING_DIR}" PARENT_SCOPE)
  if(TARGET reactive_grasp::reactive_grasp)
    return()
  endif()

  # Profile and where cargo puts its output (dev → debug/, other profiles → <profile>/).
  if(RGC_PROFILE)
    set(profile "${RGC_PROFILE}")
  elseif(RG_CARGO_PROFILE)
    set(profile "${RG_CARGO_PROFILE}")
  elseif(CMAKE_BUILD_TYPE STREQUAL "Debug")
    set(profile dev)
  else()
    set(profile release)
  endif()
  if(profile STREQUAL "dev")
    set(profile_dir debug)
  else()
    set(profile_dir "${profile}")
  endif()
  if(NOT RGC_TARGET_DIR)
    set(RGC_TARGET_DIR "${CMAKE_BINARY_DIR}/cargo")
  endif()
  set(out_dir "${RGC_TARGET_DIR}/${profile_dir}")

  find_program(CARGO_EXECUTABLE cargo HINTS "$ENV{CARGO_HOME}/bin" "$ENV{HOME}/.cargo/bin" REQUIRED)
  set(locked --locked)
  if(RGC_UNLOCKED)
    set(locked "")
  endif()

  file(GLOB_RECURSE rust_sources CONFIGURE_DEPENDS "${root}/rust-core/src/*.rs")
  set(depends ${rust_sources}
      "${root}/Cargo.toml" "${root}/Cargo.lock"
      "${root}/rust-core/Cargo.toml" "${root}/rust-core/build.rs" "${root}/rust-core/cbindgen.toml")

  set(stamp "${CMAKE_CURRENT_BINARY_DIR}/reactive_grasp_cargo.stamp")
  set(staged_real "${RGC_STAGING_DIR}/${realname}")
  set(staged_static "${RGC_STAGING_DIR}/libreactive_grasp.a")
  add_custom_command(
    OUTPUT "${stamp}"
    BYPRODUCTS "${staged_real}" "${RGC_STAGING_DIR}/${soname}" "${RGC_STAGING_DIR}/libreactive_grasp.so"
               "${staged_static}" "${out_dir}/libreactive_grasp.so" "${out_dir}/libreactive_grasp.a"
    COMMAND "${CMAKE_COMMAND}" -E env "CARGO_TARGET_DIR=${RGC_TARGET_DIR}"
            "${CARGO_EXECUTABLE}" build -p reactive_grasp --lib --profile "${profile}" ${locked}
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${RGC_STAGING_DIR}"
    # Copy (not link) into the staging dir, which then holds what install() installs:
    # libreactive_grasp.so -> libreactive_grasp.so.<ABI> -> libreactive_grasp.so.<version>.
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${out_dir}/libreactive_grasp.so" "${staged_real}"
    COMMAND "${CMAKE_COMMAND}" -E create_symlink "${realname}" "${RGC_STAGING_DIR}/${soname}"
    COMMAND "${CMAKE_COMMAND}" -E create_symlink "${soname}" "${RGC_STAGING_DIR}/libreactive_grasp.so"
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${out_dir}/libreactive_grasp.a" "${staged_static}"
    COMMAND "${CMAKE_COMMAND}" -E touch "${stamp}"
    DEPENDS ${depends}
    WORKING_DIRECTORY "${root}"
    COMMENT "cargo build -p reactive_grasp --profile ${profile} (CARGO_TARGET_DIR=${RGC_TARGET_DIR})"
    USES_TERMINAL
    VERBATIM)
  add_custom_target(reactive_grasp_cargo ALL DEPENDS "${stamp}")

  file(MAKE_DIRECTORY "${RGC_STAGING_DIR}")
  find_package(Threads REQUIRED)

  add_library(reactive_grasp::reactive_grasp SHARED IMPORTED GLOBAL)
  set_target_properties(reactive_grasp::reactive_grasp PROPERTIES
    IMPORTED_LOCATION "${staged_real}"
    IMPORTED_SONAME "${soname}"
    INTERFACE_INCLUDE_DIRECTORIES "${include_dir}")
  add_dependencies(reactive_grasp::reactive_grasp reactive_grasp_cargo)

  add_library(reactive_grasp::reactive_grasp_static STATIC IMPORTED GLOBAL)
  set_target_properties(reactive_grasp::reactive_grasp_static PROPERTIES
    IMPORTED_LOCATION "${staged_static}"
    IMPORTED_LINK_INTERFACE_LANGUAGES C
    INTERFACE_INCLUDE_DIRECTORIES "${include_dir}"
    INTERFACE_LINK_LIBRARIES "Threads::Threads;${REACTIVE_GRASP_NATIVE_STATIC_LIBS}")
  add_dependencies(reactive_grasp::reactive_grasp_static reactive_grasp_cargo)
endfunction()

# ledger/: HDF5 reproducibility ledger. Depends on core, HDF5 (C API only),
# nlohmann-json and xxHash. HDF5 stays out of the public headers, so HDF5 is a
# PRIVATE dependency; consumers see only core types and std::.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3.2 REQUIRED)

add_library(jamlab_ledger
  state_hash.cpp
  step_hash.cpp
  record.cpp
  error.cpp
  h5_util.cpp
  file_seal.cpp
  fs_util.cpp
  lock.cpp
  provenance.cpp
  ledger_file.cpp
  step_file.cpp
  index.cpp
  frames.cpp
  ledger.cpp
  ledger_open.cpp
  preparation.cpp
  ledger_verify.cpp
  ledger_branch.cpp
  testing_hooks.cpp
)
target_include_directories(jamlab_ledger PUBLIC ${PROJECT_SOURCE_DIR} ${XXHASH_INCLUDE_DIR})
target_include_directories(jamlab_ledger PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS}
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(jamlab_ledger PRIVATE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
target_link_libraries(jamlab_ledger PUBLIC jamlab_core ${XXHASH_LIBRARY}
                      PRIVATE ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES} nlohmann_json::nlohmann_json)

# --- Build provenance (recorded in every ledger, DESIGN.md rule 4) -----------
# Compiler, flags and library versions are known at configure time.
get_directory_property(_jamlab_opts COMPILE_OPTIONS)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _jamlab_bt)
set(JAMLAB_BUILD_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_jamlab_bt}} ${_jamlab_opts}")
# (JAMLAB_SANITIZE's flags are among the directory's options, set at the top.)
string(STRIP "${JAMLAB_BUILD_FLAGS}" JAMLAB_BUILD_FLAGS)
string(REPLACE ";" " " JAMLAB_BUILD_FLAGS "${JAMLAB_BUILD_FLAGS}")
string(REPLACE "\"" "\\\"" JAMLAB_BUILD_FLAGS "${JAMLAB_BUILD_FLAGS}")
set(JAMLAB_BUILD_TYPE "${CMAKE_BUILD_TYPE}")
set(JAMLAB_EIGEN_VERSION "${Eigen3_VERSION}")
configure_file(cmake/build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/ledger_build_info.hpp @ONLY)

# The source revision is taken at *build* time, not configure time: a
# configure-time `git describe` goes stale as soon as someone commits or edits
# without re-running cmake, and a wrong revision in a ledger is worse than none.
# The script rewrites the header only when the revision changes, so an
# unchanged tree recompiles nothing.
add_custom_target(jamlab_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/ledger_git_revision.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/ledger_git_revision.hpp
  COMMENT "" VERBATIM)
add_dependencies(jamlab_ledger jamlab_git_revision)

# ledger/: HDF5 reproducibility ledger. Depends on core, HDF5, nlohmann-json, xxHash.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
add_library(jamlab_ledger
  state_hash.cpp
)
target_include_directories(jamlab_ledger PUBLIC ${PROJECT_SOURCE_DIR} ${XXHASH_INCLUDE_DIR})
target_link_libraries(jamlab_ledger PUBLIC jamlab_core ${XXHASH_LIBRARY})

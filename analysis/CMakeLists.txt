# analysis/: measures on states and ledgers. Depends on core and ledger.
add_library(jamlab_analysis
  packing.cpp
  contacts.cpp
)
target_include_directories(jamlab_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jamlab_analysis PUBLIC jamlab_core jamlab_ledger)

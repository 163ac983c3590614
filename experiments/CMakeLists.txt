# experiments/: protocols and the jamlab command line.
find_package(spdlog REQUIRED)
find_package(CLI11 CONFIG QUIET)
add_library(jamlab_experiments
  sedimentation.cpp
)
target_include_directories(jamlab_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jamlab_experiments PUBLIC jamlab_core jamlab_ledger jamlab_analysis)

add_executable(jamlab main.cpp)
target_link_libraries(jamlab PRIVATE jamlab_experiments spdlog::spdlog)
if(TARGET CLI11::CLI11)
  target_link_libraries(jamlab PRIVATE CLI11::CLI11)
endif()

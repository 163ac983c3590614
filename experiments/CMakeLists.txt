# experiments/: protocols, and the jamlab command line (main.cpp, cli/).
find_package(spdlog REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3.2 REQUIRED)
add_library(jamlab_experiments
  protocols/sedimentation.cpp
  config.cpp
  setup.cpp
  protocols/relaxation.cpp
  protocols/campaign.cpp
  protocols/timed_relaxation.cpp
  cli_support.cpp
  omp_wait.cpp
  sidecar.cpp
  report.cpp
  render.cpp
  export.cpp
  external.cpp
)
target_include_directories(jamlab_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jamlab_experiments PUBLIC jamlab_core jamlab_ledger jamlab_analysis spdlog::spdlog
                      PRIVATE nlohmann_json::nlohmann_json)

# cli_support.cpp builds CLI11 validators (header-only).
if(TARGET CLI11::CLI11)
  target_link_libraries(jamlab_experiments PRIVATE CLI11::CLI11)
endif()

# Sweeps (experiments/sweep/): specs, sweep folders, executors. MPI is optional:
# -DJAMLAB_MPI=ON adds `jamlab sweep run --mpi`; the plain build needs no MPI.
option(JAMLAB_MPI "Build the MPI executor of sweeps (jamlab sweep run --mpi)" OFF)
add_library(jamlab_sweep sweep/sweep.cpp sweep/executor.cpp sweep/fig2.cpp)
target_link_libraries(jamlab_sweep PUBLIC jamlab_experiments nlohmann_json::nlohmann_json)
if(JAMLAB_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  target_sources(jamlab_sweep PRIVATE sweep/mpi_executor.cpp)
  target_compile_definitions(jamlab_sweep PRIVATE JAMLAB_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  target_link_libraries(jamlab_sweep PRIVATE MPI::MPI_C)
endif()

# The command line: main() and one file per group of verbs.
add_executable(jamlab
  main.cpp
  cli/common.cpp
  cli/campaign_verbs.cpp
  cli/check_verbs.cpp
  cli/relax_verb.cpp
  cli/config_verb.cpp
  cli/output_verbs.cpp
  cli/sediment_verb.cpp
  cli/sweep_verbs.cpp
)
target_link_libraries(jamlab PRIVATE jamlab_experiments jamlab_sweep spdlog::spdlog)
if(TARGET CLI11::CLI11)
  target_link_libraries(jamlab PRIVATE CLI11::CLI11)
endif()

# tests/experiments: integration tests of the jamlab command line (issue 4):
# resume after SIGKILL/SIGINT/SIGTERM, branch, replay (and a deliberately
# altered state), thread-count independence, config errors and a config fuzzer.
#
# The tests run the real `jamlab` binary in child processes, so they depend on
# it and get its path at compile time. Tests are registered with the prefix
# "experiments." so `ctest -R experiments` selects exactly this folder.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3.2 REQUIRED)

add_library(jamlab_cli_harness STATIC cli_harness.cpp)
target_link_libraries(jamlab_cli_harness PUBLIC jamlab_experiments nlohmann_json::nlohmann_json)
target_compile_definitions(jamlab_cli_harness PRIVATE JAMLAB_BIN="$<TARGET_FILE:jamlab>")
add_dependencies(jamlab_cli_harness jamlab)

add_executable(experiments_cli_tests
  resume_test.cpp
  branch_test.cpp
  replay_test.cpp
  relax_test.cpp
  threads_test.cpp
  omp_wait_test.cpp
  config_errors_test.cpp
  fuzz_test.cpp
  input_damage_test.cpp
  examples_test.cpp
  sweep_test.cpp
)
target_link_libraries(experiments_cli_tests PRIVATE GTest::gtest GTest::gtest_main jamlab_cli_harness jamlab_sweep
                      ${HDF5_C_LIBRARIES})
target_include_directories(experiments_cli_tests PRIVATE ${HDF5_C_INCLUDE_DIRS})
# examples_test.cpp globs this folder at test time.
target_compile_definitions(experiments_cli_tests PRIVATE JAMLAB_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_dependencies(experiments_cli_tests jamlab)
# One OpenMP thread per process (as jamlab_add_gtest does; the children
# inherit it, and --threads overrides it where a test asks for more). Each
# test runs in well under a minute on an idle 2-core machine; the guard is
# 300 s because the 1-vs-2-thread test took 114 s on a machine at load 7.
gtest_discover_tests(experiments_cli_tests TEST_PREFIX "experiments." DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")

# examples/analyse.py (h5py only) on a tiny real ledger.
add_test(NAME experiments.AnalyseExample
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/analyse_example_test.sh $<TARGET_FILE:jamlab>
                 ${PROJECT_SOURCE_DIR}/examples/analyse.py)
set_tests_properties(experiments.AnalyseExample PROPERTIES TIMEOUT 300)

# The rest window that ends a removal's relaxation (in-process, small scenes).
jamlab_add_gtest(experiments_rest_window_tests rest_window_test.cpp)

# The campaign's recorded measures against the sidecar's recomputation (in-process, a small campaign).
jamlab_add_gtest(experiments_recorded_measures_tests recorded_measures_test.cpp)

# A sweep over MPI ranks (issue 19), when jamlab is built with -DJAMLAB_MPI=ON.
if(JAMLAB_MPI)
  find_program(JAMLAB_MPIRUN NAMES mpirun mpiexec REQUIRED)
  add_test(NAME experiments.SweepMpi
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_mpi_test.sh $<TARGET_FILE:jamlab> ${JAMLAB_MPIRUN})
  set_tests_properties(experiments.SweepMpi PROPERTIES TIMEOUT 300
    ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()

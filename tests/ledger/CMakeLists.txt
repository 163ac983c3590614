# tests/ledger: the ledger's GoogleTest suite, its helper executables, the
# crash-trial script and the h5py test.
#
# Tests are registered with the prefix "ledger." (ledger.RoundTrip.*, ...) so
# that `ctest -R ledger` selects exactly this suite; jamlab_add_gtest has no
# prefix argument, hence the local variant.
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(jamlab_ledger_test_support STATIC ledger_test_support.cpp crash_harness.cpp)
target_link_libraries(jamlab_ledger_test_support PUBLIC jamlab_ledger)

# Helper executables run by the tests in child processes.
add_executable(ledger_crash_harness crash_harness_main.cpp)
target_link_libraries(ledger_crash_harness PRIVATE jamlab_ledger_test_support)
add_executable(ledger_hash_tool ledger_hash_tool.cpp)
target_link_libraries(ledger_hash_tool PRIVATE jamlab_ledger_test_support jamlab_experiments)
add_executable(ledger_size_probe ledger_size_probe.cpp)
target_link_libraries(ledger_size_probe PRIVATE jamlab_ledger_test_support jamlab_experiments)

function(ledger_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main jamlab_experiments jamlab_ledger_test_support)
  target_include_directories(${name} PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(${name} PRIVATE ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    JAMLAB_LEDGER_CRASH_HARNESS="$<TARGET_FILE:ledger_crash_harness>"
    JAMLAB_LEDGER_HASH_TOOL="$<TARGET_FILE:ledger_hash_tool>")
  add_dependencies(${name} ledger_crash_harness ledger_hash_tool)
  # Same environment as jamlab_add_gtest: one OpenMP thread, no busy-waiting
  # pool competing with the child processes these tests start.
  gtest_discover_tests(${name} TEST_PREFIX "ledger." DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endfunction()

ledger_gtest(ledger_tests
  round_trip_test.cpp
  hash_process_test.cpp
  crash_test.cpp
  corruption_test.cpp
  lock_test.cpp
  branch_replay_test.cpp
  index_test.cpp
  engine_restart_test.cpp
  size_test.cpp
  xdmf_test.cpp
)

# h5py reads index.h5 and a state (Debian's python3-h5py; the script exits 77,
# reported as skipped, only when h5py cannot be imported).
add_test(NAME ledger.h5py COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/h5py_test.py
         $<TARGET_FILE:ledger_hash_tool>)
set_tests_properties(ledger.h5py PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)

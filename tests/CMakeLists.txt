# Each subfolder owns its own targets; all are registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# Helper: one GoogleTest executable per folder. LINK names the one layer
# the tests need (core tests: jamlab_core, so they cannot reach the floors
# above it); without it, jamlab_experiments (everything).
function(jamlab_add_gtest name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "LINK" "")
  if(NOT arg_LINK)
    set(arg_LINK jamlab_experiments)
  endif()
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${arg_LINK})
  # One OpenMP thread per test unless a test asks for more (scene.threads):
  # ctest runs tests side by side, and spinning OpenMP barriers on an
  # oversubscribed machine cost more than the threads gain.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 900 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endfunction()

foreach(sub unit validation ledger experiments analysis report contact)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
if(JAMLAB_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

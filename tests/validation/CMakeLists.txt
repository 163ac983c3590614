# tests/validation/: physics validation against analytic solutions, the
# time-step limit and the determinism contract. Every test is its own CTest
# entry (gtest_discover_tests).

# Physics validation: single- and two-grain scenes and a small pile, one thread.
jamlab_add_gtest(jamlab_validation_tests
  binary_collision_test.cpp
  oblique_impact_test.cpp
  fluid_test.cpp
  incline_test.cpp
  rest_test.cpp
  time_step_test.cpp
  ellipsoid_test.cpp
  insertion_test.cpp
  relaxation_test.cpp
  restitution_scope_test.cpp
  adaptive_step_test.cpp
  active_set_test.cpp
  active_set_shapes_test.cpp
)

# Fresh-process side of the determinism tests: prints the state hash.
add_executable(determinism_probe determinism_probe.cpp)
target_link_libraries(determinism_probe PRIVATE jamlab_experiments)

# Determinism (500 grains, 1 and 2 threads, fresh processes, restart). The
# helper's passive OpenMP wait policy matters here: with spinning barriers the
# 2-thread runs were 10-30x slower than 1 thread on a 2-core machine running
# two tests at once. Timing only; the summation order fixes every bit.
jamlab_add_gtest(jamlab_determinism_tests determinism_test.cpp)
target_compile_definitions(jamlab_determinism_tests PRIVATE
  JAMLAB_DETERMINISM_PROBE="$<TARGET_FILE:determinism_probe>")
add_dependencies(jamlab_determinism_tests determinism_probe)

# tests/bench/: performance drivers. Built with the normal build (so they keep
# compiling) but deliberately NOT registered with CTest: they are measurements,
# not pass/fail tests. See docs/benchmarks.md and lammps_side_by_side.sh.

# jamlab half of the LAMMPS side-by-side benchmark.
add_executable(jamlab_bench_scene bench_scene.cpp)
target_link_libraries(jamlab_bench_scene PRIVATE jamlab_analysis)

# Google Benchmark micro-benchmark of Engine::step (1000 grains, 1 and 2 threads).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(jamlab_bench_kernel bench_kernel.cpp)
  target_link_libraries(jamlab_bench_kernel PRIVATE jamlab_experiments benchmark::benchmark)
  # Engine::step at equal N for spheres, ellipsoids and m = 4 superellipsoids
  # (tests/bench/shape_cost.sh prints the ratios).
  add_executable(jamlab_bench_shapes bench_shapes.cpp)
  target_link_libraries(jamlab_bench_shapes PRIVATE jamlab_experiments benchmark::benchmark)
endif()
# The shape benchmark's packing stepped a fixed number of steps: state hash,
# time and narrow-phase counters (profiles under callgrind, same-bits checks).
add_executable(jamlab_shape_steps shape_steps.cpp)
target_link_libraries(jamlab_shape_steps PRIVATE jamlab_experiments)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: jamlab_bench_kernel and jamlab_bench_shapes are not built "
                 "(install libbenchmark-dev)")
endif()

# tests/report: `jamlab analyse`, `report`, `render` and `export` (issue 5),
# run as the real binary in child processes on small ledgers built per test
# (tests/experiments/cli_harness). gnuplot and povray come from
# scripts/install-deps.sh; tests that need one skip when it is missing.
jamlab_add_gtest(report_tests
  report_test.cpp
  render_test.cpp
  export_test.cpp
  bad_input_test.cpp
  scene_test.cpp
  shaped_scene_test.cpp
  shaped_ledger_test.cpp
  report_test_support.cpp
  paper_overlay_test.cpp
)
target_link_libraries(report_tests PRIVATE jamlab_cli_harness)
target_include_directories(report_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/experiments)
add_dependencies(report_tests jamlab)
target_compile_definitions(report_tests PRIVATE
  JAMLAB_PAPER_VALUES="${PROJECT_SOURCE_DIR}/examples/paper/paper-values.csv")

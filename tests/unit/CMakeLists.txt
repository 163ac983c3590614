jamlab_add_gtest(jamlab_unit_tests
  test_rng.cpp
  test_neighbours.cpp
  test_conservation.cpp
  test_periodic.cpp
  test_add_remove.cpp
  test_restore_dt.cpp
)

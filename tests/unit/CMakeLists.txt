jamlab_add_gtest(jamlab_unit_tests LINK jamlab_core
  test_rng.cpp
  test_neighbours.cpp
  test_conservation.cpp
  test_periodic.cpp
  test_add_remove.cpp
  test_restore_dt.cpp
  test_contact_law.cpp
  test_wall_friction.cpp
)
# Pure core modules for non-spherical grains (no engine, no scene): own target,
# so they build and run in a second.
jamlab_add_gtest(jamlab_rigid_tests LINK jamlab_core
  test_rigid_body.cpp
  test_spheroid_drag.cpp
)

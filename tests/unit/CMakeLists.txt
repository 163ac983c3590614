jamlab_add_gtest(jamlab_unit_tests LINK jamlab_core
  rng_test.cpp
  neighbours_test.cpp
  conservation_test.cpp
  periodic_test.cpp
  add_remove_test.cpp
  restore_dt_test.cpp
  contact_law_test.cpp
  wall_friction_test.cpp
)
# Pure core modules for non-spherical grains (no engine, no scene): own target,
# so they build and run in a second.
jamlab_add_gtest(jamlab_rigid_tests LINK jamlab_core
  rigid_body_test.cpp
  spheroid_drag_test.cpp
)

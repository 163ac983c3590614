# core/: the DEM engine. Depends on Eigen, OpenMP and Random123 only.
add_library(jamlab_core
  active_set.cpp
  contact_law.cpp
  engine.cpp
  engine_setup.cpp
  engine_active.cpp
  engine_measures.cpp
  error.cpp
  force_kernel.cpp
  grain_state.cpp
  narrow_phase.cpp
  narrow_phase_walls.cpp
  neighbour_list.cpp
  rigid_body.cpp
  rng.cpp
  shaped_contacts.cpp
  sphere_contacts.cpp
  superellipsoid.cpp
  spheroid_drag.cpp
)
target_include_directories(jamlab_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jamlab_core PUBLIC OpenMP::OpenMP_CXX Eigen3::Eigen)

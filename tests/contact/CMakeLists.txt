# tests/contact/: superellipsoid geometry and narrow phase against an
# independent long-double reference (reference.cpp) and analytic cases.
add_library(jamlab_contact_reference STATIC reference.cpp)
target_link_libraries(jamlab_contact_reference PUBLIC jamlab_core)

jamlab_add_gtest(jamlab_contact_tests LINK jamlab_core
  superellipsoid_test.cpp
  narrow_phase_test.cpp
)
target_link_libraries(jamlab_contact_tests PRIVATE jamlab_contact_reference)

# Full validation: 10,000 pairs per shape class against the reference, and
# the cost table of docs/contact.md. Built, not in CTest (about a minute).
add_executable(contact_accuracy contact_accuracy.cpp)
target_link_libraries(contact_accuracy PRIVATE jamlab_contact_reference)

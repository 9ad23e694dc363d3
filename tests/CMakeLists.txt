# tests/ — unit (analytic), regression (golden outputs) and CLI tests, all through ctest.
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(unit_tests
  unit/test_contact_law.cpp
  unit/test_collisions.cpp
  unit/test_motion.cpp
  unit/test_neighbors.cpp
  unit/test_determinism.cpp
)
target_link_libraries(unit_tests PRIVATE tabletsim_core GTest::gtest_main)
target_include_directories(unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

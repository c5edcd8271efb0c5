find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)

set(BEZGA_TEST_SOURCES
  test_bezier.cpp test_composite.cpp test_executable.cpp test_executable_capsules.cpp test_freedom_genes.cpp
  test_executable_kernel.cpp test_executable_objective.cpp test_ga.cpp test_ik_extremes.cpp
  test_kinematics.cpp test_plan_size.cpp test_objective.cpp test_obstacles.cpp test_roadmap.cpp test_roadmap_free_rotation.cpp test_roadmap_orientation_layers.cpp test_plan_orientation_layers.cpp test_roadmap_grid.cpp test_robots.cpp
  test_route.cpp test_simd_atan2.cpp test_simd_ik.cpp test_simd_pose_ik.cpp test_simd_three_parallel.cpp test_simd_held_joint.cpp test_status.cpp
  test_three_parallel.cpp test_search_ik.cpp test_trajectory.cpp test_robot_geometry.cpp test_mesh_distance.cpp
  test_cell.cpp test_cell_exact.cpp test_capsule_mesh_distance.cpp test_cell_results.cpp test_ik_panda.cpp
  test_redundant_arm.cpp test_sub_arm.cpp test_evaluation_shortcuts.cpp test_roadmap_cell_verdicts.cpp test_roadmap_crossing.cpp test_roadmap_seam.cpp
  test_between_samples.cpp test_trajectory_joints.cpp test_redundant_plan.cpp test_sphere_cover.cpp)
add_executable(bezga_tests ${BEZGA_TEST_SOURCES})
target_include_directories(bezga_tests PRIVATE ${orocos_kdl_INCLUDE_DIRS})
# Private solvers tested on their own (test_ik_panda.cpp: kinematics/ik_panda.hpp).
target_include_directories(bezga_tests PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
target_include_directories(bezga_tests SYSTEM PRIVATE ${BEZGA_KDL_PARSER_INCLUDE_DIR} ${BEZGA_URDFDOM_INCLUDE_DIR})
# kdl_parser: test_robots.cpp checks bezga's URDF import against KDL's own parse of each shipped file.
target_link_libraries(bezga_tests PRIVATE bezga::core GTest::gtest_main ${orocos_kdl_LIBRARIES} ${BEZGA_KDL_PARSER_LIBRARY} fcl
  OpenMP::OpenMP_CXX)
# urdfdom: test_ik_panda.cpp reads the Panda's joint limits from its URDF.
target_link_libraries(bezga_tests PRIVATE ${BEZGA_URDFDOM_MODEL_LIBRARY})
target_compile_definitions(bezga_tests PRIVATE BEZGA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(bezga_tests DISCOVERY_TIMEOUT 60)

# The installed CMake package works for a C++ user: install, configure examples/cpp and the
# README's C++ block against it, build and run both.
add_test(NAME installed_package_example
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/cpp
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed_example -DGENERATOR=${CMAKE_GENERATOR}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/installed_example.cmake)

find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)

file(GLOB BEZGA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(bezga_tests ${BEZGA_TEST_SOURCES})
target_include_directories(bezga_tests PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_include_directories(bezga_tests SYSTEM PRIVATE ${BEZGA_KDL_PARSER_INCLUDE_DIR} ${BEZGA_URDFDOM_INCLUDE_DIR})
# kdl_parser: test_robots.cpp checks bezga's URDF import against KDL's own parse of each shipped file.
target_link_libraries(bezga_tests PRIVATE bezga::core GTest::gtest_main ${orocos_kdl_LIBRARIES} ${BEZGA_KDL_PARSER_LIBRARY} fcl
  OpenMP::OpenMP_CXX)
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

find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)

file(GLOB BEZGA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(bezga_tests ${BEZGA_TEST_SOURCES})
target_include_directories(bezga_tests PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bezga_tests PRIVATE bezga::core GTest::gtest_main ${orocos_kdl_LIBRARIES} fcl OpenMP::OpenMP_CXX)
include(GoogleTest)
gtest_discover_tests(bezga_tests DISCOVERY_TIMEOUT 60)

# bench/peers/ompl_constrained: OMPL's constrained planning as a peer of bezga (bench/compare/ompl_peer.py
# runs it). Benchmark only: built when BEZGA_BUILD_OMPL_PEER is ON and CMake finds OMPL (Debian's
# libompl-dev, which neither the core, the Python package nor CI needs).
find_package(ompl QUIET)
if(NOT OMPL_FOUND)
  message(WARNING "BEZGA_BUILD_OMPL_PEER is ON but OMPL was not found (apt-get install libompl-dev): bench/peers not built")
  return()
endif()
add_executable(ompl_constrained ompl_constrained.cpp tool_axis_problem.cpp)
target_include_directories(ompl_constrained SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(ompl_constrained PRIVATE bezga::core ${OMPL_LIBRARIES})

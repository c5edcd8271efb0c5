find_package(benchmark REQUIRED)
foreach(name IN ITEMS bench_ik bench_plan)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE bezga::core benchmark::benchmark OpenMP::OpenMP_CXX)
endforeach()

# bench/ik_instructions.cpp: the marked solve_ik_batch call that bench/tools/step_count.c counts.
add_executable(ik_instructions ${CMAKE_CURRENT_SOURCE_DIR}/ik_instructions.cpp)
target_link_libraries(ik_instructions PRIVATE bezga::core)

# bench/opw_compare.cpp: bezga against opw_kinematics (header-only, not shipped here) on the same
# poses, built only when the path of an opw_kinematics checkout's include/ folder is given.
set(BEZGA_OPW_KINEMATICS_INCLUDE "" CACHE PATH "opw_kinematics include/ folder for bench/opw_compare.cpp (optional)")
if(BEZGA_OPW_KINEMATICS_INCLUDE)
  add_executable(opw_compare ${CMAKE_CURRENT_SOURCE_DIR}/opw_compare.cpp)
  target_include_directories(opw_compare SYSTEM PRIVATE ${BEZGA_OPW_KINEMATICS_INCLUDE})
  target_link_libraries(opw_compare PRIVATE bezga::core benchmark::benchmark)
endif()

# bench/bench_panda_ik.cpp: the Panda's private closed form at a fixed joint 7, timed, and its
# answers for bench/bench_panda_ik.py (ik-geo's cross-check).
add_executable(bench_panda_ik ${CMAKE_CURRENT_SOURCE_DIR}/bench_panda_ik.cpp)
target_include_directories(bench_panda_ik PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
target_link_libraries(bench_panda_ik PRIVATE bezga::core)

# bench/peers/: OMPL's constrained planner against Debian's libompl-dev (optional, off by default).
option(BEZGA_BUILD_OMPL_PEER "Build bench/peers/ompl_constrained (needs libompl-dev)" OFF)
if(BEZGA_BUILD_OMPL_PEER)
  add_subdirectory(peers)
endif()

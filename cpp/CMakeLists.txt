# The C++ core: knows nothing of Python.
include(GNUInstallDirs)  # before CMAKE_INSTALL_INCLUDEDIR is used in the include directories below
# The sources by domain (the folders of include/bezga and src mirror each other; README "Layout").
# Listed, not globbed: a new file is a deliberate change to this list.
set(BEZGA_CORE_SOURCES
  src/core/triangle_mesh.cpp src/core/mesh_file.cpp
  src/kinematics/robot.cpp src/kinematics/robot_presets.cpp src/kinematics/urdf.cpp src/kinematics/urdf_file.cpp
  src/kinematics/urdf_chain.cpp src/kinematics/package_path.cpp src/kinematics/capsule_fit.cpp src/kinematics/srdf.cpp
  src/kinematics/ik.cpp src/kinematics/ik_three_parallel.cpp src/kinematics/ik_search.cpp src/kinematics/ik_held_joint.cpp
  src/kinematics/ik_panda.cpp src/kinematics/urdf_axes.cpp
  src/kinematics/redundant_arm.cpp src/kinematics/redundant_arm_presets.cpp
  src/kinematics/ik_arm_angle.cpp
  src/kinematics/urdf_redundant.cpp src/kinematics/sub_arm.cpp
  src/kinematics/simd/variant.cpp src/kinematics/simd/setup.cpp src/kinematics/simd/kernel_items.cpp
  src/kinematics/simd/ik_batch.cpp src/kinematics/simd/fk_batch.cpp
  src/geometry/bezier.cpp src/geometry/composite.cpp
  src/collision/obstacles.cpp src/collision/capsules.cpp src/collision/mesh_distance.cpp
  src/collision/shapes.cpp src/collision/cell.cpp src/collision/point_cloud_file.cpp src/collision/point_tree.cpp
  src/collision/path_clearance.cpp src/collision/motion_bound.cpp src/collision/capsule_mesh_distance.cpp
  src/collision/mesh_mesh_distance.cpp src/collision/sphere_cover.cpp src/collision/support_planes.cpp
  src/analysis/executable.cpp src/analysis/route.cpp src/analysis/between_samples.cpp
  src/planning/scenario.cpp src/planning/status.cpp src/planning/plan_size.cpp
  src/planning/ga.cpp src/planning/eval_pool.cpp
  src/planning/objective.cpp src/planning/objective_paper.cpp src/planning/objective_executable.cpp
  src/planning/planner.cpp src/planning/freedom_genes.cpp src/planning/redundant_plan.cpp
  src/planning/roadmap/grid.cpp src/planning/roadmap/pinned.cpp src/planning/roadmap/search.cpp
  src/planning/roadmap/check.cpp src/planning/roadmap/ends.cpp src/planning/roadmap/repair.cpp
  src/planning/roadmap/diagnose.cpp src/planning/roadmap/verdict.cpp src/planning/roadmap/plan.cpp
  src/planning/roadmap/fit.cpp src/planning/roadmap/free_rotation.cpp
  src/planning/roadmap/orientation_layers.cpp src/planning/roadmap/crossing.cpp
  src/trajectory/spline.cpp src/trajectory/trajectory.cpp
  # The seven-joint batch IK (kinematics), last: new files here leave the unity batches above as they are.
  src/kinematics/redundant_rows.cpp src/kinematics/simd/redundant_batch.cpp)
add_library(bezga_core ${BEZGA_CORE_SOURCES})
add_library(bezga::core ALIAS bezga_core)
set_target_properties(bezga_core PROPERTIES EXPORT_NAME core OUTPUT_NAME bezga)
target_include_directories(bezga_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Private headers (src/detail, a kernel's own headers) are included relative to src and never installed.
target_include_directories(bezga_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# xsimd is header-only; its Debian target drags in xtl, which nothing here needs.
target_include_directories(bezga_core SYSTEM PRIVATE ${xsimd_INCLUDE_DIRS})
target_include_directories(bezga_core SYSTEM PRIVATE ${BEZGA_KDL_PARSER_INCLUDE_DIR} ${BEZGA_URDFDOM_INCLUDE_DIR}
  ${BEZGA_ROSCONSOLE_INCLUDE_DIR})
target_link_libraries(bezga_core PUBLIC Eigen3::Eigen PRIVATE fcl assimp::assimp OpenMP::OpenMP_CXX
  ${BEZGA_KDL_PARSER_LIBRARY} orocos-kdl ${BEZGA_URDFDOM_MODEL_LIBRARY} ${BEZGA_TINYXML2_LIBRARY} ${BEZGA_CONSOLE_BRIDGE_LIBRARY}
  ${BEZGA_ROSCONSOLE_LIBRARY} ${BEZGA_ROSCONSOLE_BACKEND_LIBRARY})
target_compile_definitions(bezga_core PRIVATE BEZGA_VERSION="${PROJECT_VERSION}")
target_compile_options(bezga_core PRIVATE -Wall -Wextra -Wpedantic)

# SIMD variants of the batch kernels (see src/kinematics/simd/variant.cpp).
set(_simd ${BEZGA_SIMD})
if(_simd STREQUAL "dispatch" AND NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i.86)$")
  message(STATUS "bezga: no x86 SIMD variants for ${CMAKE_SYSTEM_PROCESSOR}; the batch IK runs scalar")
  set(_simd scalar)
endif()
if(_simd STREQUAL "dispatch")
  set(_variants sse2 avx2 avx512)
  set(_flags_sse2 "-msse2")
  set(_flags_avx2 "-mavx2;-mfma;-mbmi2")
  set(_flags_avx512 "-mavx512f;-mavx512dq;-mavx512cd;-mavx512bw;-mavx512vl;-mfma;-mbmi2")
  foreach(v IN LISTS _variants)
    set(_src ${CMAKE_CURRENT_SOURCE_DIR}/src/kinematics/simd/ik_${v}.cpp)
    target_sources(bezga_core PRIVATE ${_src})
    # A unity build (CMAKE_UNITY_BUILD) must never merge a kernel into code built without its flags.
    set_source_files_properties(${_src} PROPERTIES COMPILE_OPTIONS "${_flags_${v}}" SKIP_UNITY_BUILD_INCLUSION ON)
  endforeach()
  target_compile_definitions(bezga_core PRIVATE BEZGA_SIMD_DISPATCH=1)
elseif(_simd STREQUAL "native")
  # On the kernel's file only: the rest of the library must keep the ABI (Eigen's alignment)
  # that code including its headers sees.
  set(_src ${CMAKE_CURRENT_SOURCE_DIR}/src/kinematics/simd/ik_native.cpp)
  target_sources(bezga_core PRIVATE ${_src})
  set_source_files_properties(${_src} PROPERTIES COMPILE_OPTIONS "-march=native" SKIP_UNITY_BUILD_INCLUSION ON)
  target_compile_definitions(bezga_core PRIVATE BEZGA_SIMD_NATIVE=1)
endif()

include(CMakePackageConfigHelpers)
install(TARGETS bezga_core EXPORT bezgaTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cpp
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cpp)
install(DIRECTORY include/bezga DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT cpp)
install(EXPORT bezgaTargets NAMESPACE bezga:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bezga COMPONENT cpp)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/bezgaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/bezgaConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bezga)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/bezgaConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/bezgaConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/bezgaConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bezga COMPONENT cpp)

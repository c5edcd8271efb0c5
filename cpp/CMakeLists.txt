# The C++ core: knows nothing of Python.
include(GNUInstallDirs)  # before CMAKE_INSTALL_INCLUDEDIR is used in the include directories below
file(GLOB BEZGA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bezga_core ${BEZGA_CORE_SOURCES})
add_library(bezga::core ALIAS bezga_core)
set_target_properties(bezga_core PROPERTIES EXPORT_NAME core OUTPUT_NAME bezga)
target_include_directories(bezga_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# xsimd is header-only; its Debian target drags in xtl, which nothing here needs.
target_include_directories(bezga_core SYSTEM PRIVATE ${xsimd_INCLUDE_DIRS})
target_include_directories(bezga_core SYSTEM PRIVATE ${BEZGA_KDL_PARSER_INCLUDE_DIR} ${BEZGA_URDFDOM_INCLUDE_DIR})
target_link_libraries(bezga_core PUBLIC Eigen3::Eigen PRIVATE fcl OpenMP::OpenMP_CXX
  ${BEZGA_KDL_PARSER_LIBRARY} orocos-kdl ${BEZGA_URDFDOM_MODEL_LIBRARY} ${BEZGA_TINYXML2_LIBRARY} ${BEZGA_CONSOLE_BRIDGE_LIBRARY})
target_compile_definitions(bezga_core PRIVATE BEZGA_VERSION="${PROJECT_VERSION}")
target_compile_options(bezga_core PRIVATE -Wall -Wextra -Wpedantic)

# SIMD variants of the batch kernels (see simd/dispatch.cpp).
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
    set(_src ${CMAKE_CURRENT_SOURCE_DIR}/src/simd/ik_${v}.cpp)
    target_sources(bezga_core PRIVATE ${_src})
    set_source_files_properties(${_src} PROPERTIES COMPILE_OPTIONS "${_flags_${v}}")
  endforeach()
  target_compile_definitions(bezga_core PRIVATE BEZGA_SIMD_DISPATCH=1)
elseif(_simd STREQUAL "native")
  # On the kernel's file only: the rest of the library must keep the ABI (Eigen's alignment)
  # that code including its headers sees.
  set(_src ${CMAKE_CURRENT_SOURCE_DIR}/src/simd/ik_native.cpp)
  target_sources(bezga_core PRIVATE ${_src})
  set_source_files_properties(${_src} PROPERTIES COMPILE_OPTIONS "-march=native")
  target_compile_definitions(bezga_core PRIVATE BEZGA_SIMD_NATIVE=1)
endif()
target_sources(bezga_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/simd/dispatch.cpp)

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

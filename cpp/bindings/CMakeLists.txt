# The one thin layer between the C++ core and Python.
find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

file(GLOB BEZGA_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
python_add_library(_core MODULE ${BEZGA_BINDING_SOURCES} WITH_SOABI)
target_link_libraries(_core PRIVATE pybind11::headers bezga::core)
target_compile_definitions(_core PRIVATE VERSION_INFO="${PROJECT_VERSION}")
install(TARGETS _core DESTINATION bezga COMPONENT python)

# Embedding bezga from C++: build against the installed CMake package.
#   cmake --install <bezga build> --prefix <prefix> --component cpp
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build/example
cmake_minimum_required(VERSION 3.18)
project(bezga_example LANGUAGES CXX)
find_package(bezga 0.1 REQUIRED)
add_executable(ik_example ik_example.cpp)
target_link_libraries(ik_example PRIVATE bezga::core)

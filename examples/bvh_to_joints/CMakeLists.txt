# A consumer of an installed maskctl: configure with -DCMAKE_PREFIX_PATH=<maskctl's prefix>.
cmake_minimum_required(VERSION 3.25)
project(bvh_to_joints LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(maskctl 0.1 REQUIRED)
add_executable(bvh_to_joints main.cpp)
# The skeleton and formats alone: no libtorch, no geometry libraries.
target_link_libraries(bvh_to_joints PRIVATE maskctl::base)

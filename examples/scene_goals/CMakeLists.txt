# A consumer of an installed maskctl: configure with -DCMAKE_PREFIX_PATH=<maskctl's prefix>.
cmake_minimum_required(VERSION 3.25)
project(scene_goals LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(maskctl 0.1 REQUIRED)
add_executable(scene_goals main.cpp)
target_link_libraries(scene_goals PRIVATE maskctl::maskctl)
# The shipped weights and goal specs, where the install put them.
target_compile_definitions(scene_goals PRIVATE MASKCTL_DATA_DIR="${maskctl_DATA_DIR}")

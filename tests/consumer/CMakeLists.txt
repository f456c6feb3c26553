# A tiny project that uses an installed sonarmap through find_package, as a user's would.
cmake_minimum_required(VERSION 3.25)
project(sonarmap_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(sonarmap 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sonarmap::sonarmap)
# The metrics alone: must build and run without the simulator's Embree and assimp.
add_executable(eval_consumer eval_main.cpp)
target_link_libraries(eval_consumer PRIVATE sonarmap::eval)

# An outside project built against an installed slambot (find_package), by tools/package/test.
cmake_minimum_required(VERSION 3.22)
project(slambot_package_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(slambot 0.1 REQUIRED)
# Only the estimation core: Eigen and slambot::slam.
add_executable(geometry_only geometry_only.cpp)
target_link_libraries(geometry_only PRIVATE slambot::slam)
# A scenario simulated and run through MonoSLAM: slambot::sim.
add_executable(run_scenario run_scenario.cpp)
target_link_libraries(run_scenario PRIVATE slambot::sim)

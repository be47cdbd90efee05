# A project outside staircase that uses the installed library, as a user's would.
cmake_minimum_required(VERSION 3.25)
project(staircase_consumer LANGUAGES CXX)
find_package(staircase REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE staircase::staircase)

# A tiny external robot program that finds the installed library with find_package(locus_mrpt).
cmake_minimum_required(VERSION 3.16)
project(locus_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(locus_mrpt REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE locus::odometry locus::interop)

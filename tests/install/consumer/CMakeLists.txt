# A project outside vapr that uses the installed format library, as a user's would.
cmake_minimum_required(VERSION 3.25)
project(vapr_consumer LANGUAGES CXX)
find_package(vapr 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vapr::core)

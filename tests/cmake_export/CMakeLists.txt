# A small consumer of an installed hmpc: find_package(hmpc) and link its libraries.
cmake_minimum_required(VERSION 3.22)
project(hmpc_consumer LANGUAGES CXX)
find_package(hmpc REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE hmpc::query)

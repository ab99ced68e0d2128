# A user's program in a project declared C++ only (issue 36): find_package(quadmr) must
# enable what its dependencies need (FindMPI's C component needs the C language; the
# package config enables it).
cmake_minimum_required(VERSION 3.22)
project(quadmr_cxx_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(quadmr 0.1 REQUIRED)
add_executable(pde_consumer ../pde_consumer.cc)
target_link_libraries(pde_consumer PRIVATE quadmr::studies)

# A user's own program built against an installed quadmr (cmake --install), as the
# install test does: find_package, register a partition and a model, run a study.
cmake_minimum_required(VERSION 3.22)
project(quadmr_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(quadmr 0.1 REQUIRED)
add_executable(consumer consumer.cc onewaycouple.cc)
target_link_libraries(consumer PRIVATE quadmr::studies)
# A user's model with an additive split (issue 28) under arkode-mri.
add_executable(split_consumer split_consumer.cc)
target_link_libraries(split_consumer PRIVATE quadmr::studies)

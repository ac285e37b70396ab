# A user project consuming an installed neuromod through find_package (exercised by the test
# suite: tests/install_consumer_test.sh installs the build and builds this against it).
cmake_minimum_required(VERSION 3.25)
project(neuromod_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(neuromod REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE neuromod::neuromod)
# The torch-free layer alone is enough for the environments and the protocol.
add_executable(consumer_core main.cc)
target_link_libraries(consumer_core PRIVATE neuromod::core)

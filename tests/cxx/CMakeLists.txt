# tests/cxx/CMakeLists.txt -- a CMake project using the installed vmm through find_package(vmm)
# (tests/test_install.sh configures it with CMAKE_PREFIX_PATH=PREFIX, VMM_STATIC OFF and ON).
cmake_minimum_required(VERSION 3.13)
project(vmm_consumer C CXX)
find_package(vmm 0.9 REQUIRED)
add_executable(consumer_c consumer.c)
target_link_libraries(consumer_c PRIVATE vmm::vmm)
add_executable(consumer_cxx consumer.cpp)
target_link_libraries(consumer_cxx PRIVATE vmm::host)

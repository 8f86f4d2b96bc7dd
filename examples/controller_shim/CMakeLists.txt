# The example controller shim, built against an installed stewart-calib only:
#   cmake -S examples/controller_shim -B shim-build -DCMAKE_PREFIX_PATH=/usr   (or the prefix of cmake --install)
cmake_minimum_required(VERSION 3.16)
project(stewart_controller_shim LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(stewart_calib 0.1 CONFIG REQUIRED)

add_executable(controller-shim main.cpp)
target_link_libraries(controller-shim PRIVATE stewart_calib::stewart_controller_kit)

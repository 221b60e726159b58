# A downstream CMake project using an installed myoface (docs/embedding.md).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<myoface install prefix> && cmake --build build
cmake_minimum_required(VERSION 3.16)
project(myoface_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(myoface 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE myoface::runtime myoface::default_rig myoface::platform)

# The installed frame pipeline embedded in a program of its own (needs the platform's
# frame sources and dlib detector, as `myoface run` does).
add_executable(consumer_pipeline pipeline_main.cpp)
target_link_libraries(consumer_pipeline PRIVATE myoface::pipeline myoface::default_rig
                      myoface::platform)

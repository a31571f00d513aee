# A program outside the particles tree, built against an installed particles:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=<install prefix> && cmake --build build-embed
cmake_minimum_required(VERSION 3.25)
project(particles_embed LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(particles 0.1 CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_executable(embed main.cpp host_pool.hpp)
target_compile_options(embed PRIVATE -Wall -Wextra)
target_link_libraries(embed PRIVATE particles::core Threads::Threads)

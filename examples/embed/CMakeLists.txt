# Two programs built against an installed Relief (find_package), out of Relief's tree:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=/where/relief/is/installed && cmake --build build-embed
# relief-embed-print: loads a material (the embedded default without an argument), generates GLSL 4.50 and prints
# the fragment shader. relief-embed-render: renders a material into a framebuffer the program made itself.
cmake_minimum_required(VERSION 3.22)
project(relief_embed_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Relief 0.1 CONFIG REQUIRED)

add_executable(relief-embed-print main.cpp)
target_link_libraries(relief-embed-print PRIVATE Relief::core)

add_executable(relief-embed-render render.cpp)
target_link_libraries(relief-embed-render PRIVATE Relief::gl)

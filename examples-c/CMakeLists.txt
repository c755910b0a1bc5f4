# Builds the C and C++ examples against an installed ocean-nav, found by find_package:
#
#   scripts/install.sh --prefix "$HOME/.local"
#   cmake -S examples-c -B build/examples-cmake -DCMAKE_PREFIX_PATH="$HOME/.local"
#   cmake --build build/examples-cmake
#
# Each NAME.c becomes NAME (shared library) and NAME-static (static library); each NAME.cpp
# becomes NAME.
cmake_minimum_required(VERSION 3.16)
project(ocean_nav_examples LANGUAGES C CXX)

find_package(ocean_nav 0.3 REQUIRED)
find_package(Threads REQUIRED)

option(OCEAN_NAV_EXAMPLES_STATIC "Also link every C example to the static library" ON)

set(warnings -Wall -Wextra -Wpedantic -Werror)
file(GLOB c_examples CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.c")
file(GLOB cxx_examples CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")

foreach(source IN LISTS c_examples)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE ocean_nav::ocean_nav m)
  set_target_properties(${name} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(${name} PRIVATE ${warnings})
  if(OCEAN_NAV_EXAMPLES_STATIC)
    add_executable(${name}-static "${source}")
    target_link_libraries(${name}-static PRIVATE ocean_nav::ocean_nav_static m)
    set_target_properties(${name}-static PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
    target_compile_options(${name}-static PRIVATE ${warnings})
  endif()
endforeach()

foreach(source IN LISTS cxx_examples)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE ocean_nav::ocean_nav Threads::Threads)
  set_target_properties(${name} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(${name} PRIVATE ${warnings})
endforeach()

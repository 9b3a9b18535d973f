cmake_minimum_required(VERSION 3.18)
project(brakecurve VERSION 0.1.0 LANGUAGES C)
include(GNUInstallDirs)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(BC_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(BC_WERROR "Treat warnings as errors" ON)

add_compile_options(-Wall -Wextra -Wconversion -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
if(BC_WERROR)
  add_compile_options(-Werror)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(BC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer targets for every parser (clang only): cmake -DCMAKE_C_COMPILER=clang -DBC_FUZZ=ON.
# Everything is instrumented for coverage so the fuzzer sees the parsers' branches.
option(BC_FUZZ "Build the libFuzzer targets and their smoke tests (needs clang)" OFF)
if(BC_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)

enable_testing()

add_subdirectory(lib)
add_subdirectory(idl)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(bench)
add_subdirectory(examples)
add_subdirectory(tests)
add_subdirectory(systemd)

if(BC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

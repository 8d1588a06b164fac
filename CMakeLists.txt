cmake_minimum_required(VERSION 3.22)
project(sds VERSION 0.1.0 LANGUAGES C CXX)

# SDS: a developmental system that grows organic form from .genome files.
# Two worlds meet at one header: the compiler (compiler/) and the runtime (runtime/).

option(SDS_BUILD_TESTS "Build the test suite" ON)
option(SDS_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SDS_HEAVY_VALIDATION "Validate every invariant after every operation" OFF)
option(SDS_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(SDS_NATIVE "Compile for this machine's processor (-march=native): not portable to older processors, and Eigen then uses fused multiply-adds (results may differ in the last bit)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

add_compile_options(-Wall -Wextra)
# The compiler never fuses a multiply and an add on its own (our arithmetic is what the source
# says on every processor). A native build (SDS_NATIVE) on a processor with AVX-512 or FMA still
# differs where Eigen calls FMA instructions itself; on this machine every example's state hash
# came out the same, but that is not guaranteed.
add_compile_options(-ffp-contract=off)
# Math functions never set errno (nothing reads it): a square root is one instruction, and loops of
# them vectorize. The same results.
add_compile_options(-fno-math-errno)
if(SDS_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SDS_HAS_MARCH_NATIVE)
  if(SDS_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
if(SDS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SDS_HEAVY_VALIDATION)
  add_compile_definitions(SDS_HEAVY_VALIDATION=1)
endif()

include(GNUInstallDirs)
set(SDS_STDLIB_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/sds/stdlib)

find_package(antlr4-runtime REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_program(ANTLR4_TOOL antlr4 REQUIRED)

add_subdirectory(compiler)
add_subdirectory(runtime)
add_subdirectory(cli)

install(DIRECTORY stdlib/std DESTINATION ${SDS_STDLIB_INSTALL_DIR})

if(SDS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

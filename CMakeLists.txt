# vesicle: phase-field vesicle energies, relaxation and transition paths on mirror-walled grids.
cmake_minimum_required(VERSION 3.18)
project(vesicle C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VESICLE_WERROR "Treat warnings as errors" OFF)
option(VESICLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(MPI REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET petsc)
pkg_check_modules(HDF5MPI REQUIRED IMPORTED_TARGET hdf5-openmpi)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)
# SLEPc (the index of a stationary state: hessian_index.c); Debian's slepc-dev ships slepc.pc
pkg_check_modules(SLEPC REQUIRED IMPORTED_TARGET slepc)
find_library(MATH_LIB m)

add_compile_definitions(_POSIX_C_SOURCE=200809L)
# -Wfloat-conversion: a real added into an integer truncates silently (it made the first path
# drop every state closer than 1 to the last kept one, and -Wall said nothing)
add_compile_options(-Wall -Wextra -Wfloat-conversion)
if(VESICLE_WERROR)
  add_compile_options(-Werror)
endif()
if(VESICLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# one folder per layer (src/README.md, Layout); the entry point is the executable's alone
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
list(REMOVE_ITEM CORE_SOURCES ${CMAKE_SOURCE_DIR}/src/commands/main.c)
add_library(vesicle_core STATIC ${CORE_SOURCES})
target_include_directories(vesicle_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
find_path(HYPRE_INCLUDE_DIR HYPRE_struct_ls.h PATH_SUFFIXES hypre REQUIRED)
find_library(HYPRE_LIBRARY HYPRE REQUIRED)
target_include_directories(vesicle_core PUBLIC ${HYPRE_INCLUDE_DIR})
target_link_libraries(vesicle_core PUBLIC ${HYPRE_LIBRARY} PkgConfig::SLEPC PkgConfig::PETSC PkgConfig::HDF5MPI PkgConfig::FFTW MPI::MPI_C ${MATH_LIB})

add_executable(vesicle src/commands/main.c)
target_link_libraries(vesicle PRIVATE vesicle_core)
add_executable(bench_solve tools/bench_solve.c)
target_link_libraries(bench_solve PRIVATE vesicle_core)

enable_testing()
add_subdirectory(tests)
add_executable(bench_string_tangent tools/bench_string_tangent.c)
target_link_libraries(bench_string_tangent PRIVATE vesicle_core)

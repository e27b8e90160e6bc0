# agridem: coupled multibody-DEM simulator for agricultural machine design.
# Module = folder = namespace = CMake target; dependencies point one way:
#   dem (Eigen only)  machine (Eigen, Bullet, assimp)  coupling (dem + machine)  apps (I/O)
cmake_minimum_required(VERSION 3.20)
project(agridem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AGRIDEM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AGRIDEM_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(AGRIDEM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (ON in CI)" OFF)
option(AGRIDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(cmake/agridem_warnings.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
# Bullet in double precision: the .pc file defines BT_USE_DOUBLE_PRECISION, which every
# target that includes Bullet headers must see (the ABI depends on it), so it is PUBLIC
# on the imported target.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(assimp REQUIRED)

if(AGRIDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(dem)
add_subdirectory(machine)
add_subdirectory(coupling)
add_subdirectory(apps)

if(AGRIDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(AGRIDEM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

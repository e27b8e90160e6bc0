# machine: rigid machine parts (Bullet, double precision) and their triangle meshes (assimp).
# The only target that sees Bullet and assimp. Public headers (machine.h, types.h,
# mesh_import.h) carry Eigen and std types only, so Bullet and assimp link PRIVATE.
add_library(agridem_machine
  mesh_import.cpp
  mesh_assembly.cpp
  mass_properties.cpp
  kinematic_motion.cpp
  machine.cpp
  machine_checkpoint.cpp
)
add_library(agridem::machine ALIAS agridem_machine)

# Users write #include "machine/machine.h": the repository root is the include root.
target_include_directories(agridem_machine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_compile_features(agridem_machine PUBLIC cxx_std_20)
target_link_libraries(agridem_machine
  PUBLIC Eigen3::Eigen
  PRIVATE PkgConfig::BULLET assimp::assimp)
# Bullet's and assimp's headers are not clean under -Wshadow -Wold-style-cast -Wpedantic:
# include them as SYSTEM so our warnings-as-errors build stays quiet about them.
# (Imported targets' include directories are SYSTEM already; Bullet's is repeated here
# explicitly. assimp's is /usr/include, which must not be re-added as -isystem.)
target_include_directories(agridem_machine SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
agridem_set_warnings(agridem_machine)

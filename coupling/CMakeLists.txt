# coupling: the co-simulation of the DEM (dem/) and the machine parts (machine/), the wall
# bindings between them and the energy ledger. The only module that sees both dem and machine;
# its public headers carry Eigen, std, dem and machine types only (no Bullet or assimp type).
add_library(agridem_coupling
  wall_binding.cpp
  energy_ledger.cpp
  simulation.cpp
  simulation_checkpoint.cpp
)
add_library(agridem::coupling ALIAS agridem_coupling)
target_include_directories(agridem_coupling PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_features(agridem_coupling PUBLIC cxx_std_20)
target_link_libraries(agridem_coupling PUBLIC agridem::dem agridem::machine)
agridem_set_warnings(agridem_coupling)

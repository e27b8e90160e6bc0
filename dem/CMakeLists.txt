# DEM core: particles, contacts, walls. Depends on Eigen only.
add_library(agridem_dem
  world.cpp
  step_status.cpp
  validate.cpp
  templates.cpp
  neighbor_grid.cpp
  wall_motion_bound.cpp
  contacts.cpp
  walls.cpp
  wall_mass.cpp
  clump_integrator.cpp
  load_watch.cpp
  domain.cpp
  world_checkpoint.cpp
)
add_library(agridem::dem ALIAS agridem_dem)
target_include_directories(agridem_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(agridem_dem PUBLIC Eigen3::Eigen)
# Threads of the step: OpenMP (GCC's libgomp), chunks whose results do not depend on the thread
# count (dem/parallel.h).
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(agridem_dem PRIVATE OpenMP::OpenMP_CXX)
agridem_set_warnings(agridem_dem)
# The step never reads errno: without it std::sqrt is one instruction and batches of square
# roots vectorise (dem/contacts.cpp).
target_compile_options(agridem_dem PRIVATE -fno-math-errno)
# Bonded-particle models and the internode builder add their sources here.
include(${CMAKE_CURRENT_LIST_DIR}/bonds.cmake OPTIONAL)

# dem tests: one file per source file; groups list extra sources in their own .cmake.
set(AGRIDEM_DEM_TEST_SOURCES world_test.cpp templates_test.cpp walls_test.cpp bond_kernels_test.cpp threads_test.cpp
    domain_test.cpp clump_integrator_test.cpp
    neighbor_grid_test.cpp world_checkpoint_test.cpp
    wall_mass_test.cpp contacts_test.cpp step_status_test.cpp
    wall_motion_bound_test.cpp)
include(${CMAKE_CURRENT_LIST_DIR}/bonds.cmake OPTIONAL)   # appends to AGRIDEM_DEM_TEST_SOURCES
agridem_add_test(dem_tests SOURCES ${AGRIDEM_DEM_TEST_SOURCES} LIBS agridem::dem)

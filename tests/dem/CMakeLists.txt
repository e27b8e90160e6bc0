agridem_add_test(dem_tests
  SOURCES world_test.cpp templates_test.cpp walls_test.cpp
  LIBS agridem::dem)

# Bond laws, breakage and the internode builder (dem/bond_*.cpp, dem/specimen.cpp).
list(APPEND AGRIDEM_DEM_TEST_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/bonds_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bond_energy_books_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/specimen_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/specimen_tissue_test.cpp
  ${CMAKE_CURRENT_LIST_DIR}/specimen_bending_test.cpp
)
# The 100 000-step internode at rest takes about 20 s: its own target, label "slow".
agridem_add_test(dem_bonds_slow_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/bonds_slow_test.cpp
  LIBS agridem::dem
  LABELS slow)
# Four-point bending of the tissue rule's internode at 1/2 and 1/3 of the study's radius.
agridem_add_test(dem_specimen_bending_slow_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/specimen_bending_slow_test.cpp
  LIBS agridem::dem
  LABELS slow)

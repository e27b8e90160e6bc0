# G9-G12 of verification.md: bonded-sphere beams against closed forms, for both bond laws.
agridem_add_test(verification_bond_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/g09_g12_bonds_test.cpp
  LIBS agridem::dem)

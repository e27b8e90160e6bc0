# Contact-law verification cases G1-G8 and G14: docs/verification.md lists, for each, what is
# run, the expected value and its source, the tolerance and the value agridem gets.
agridem_add_test(verification_contact_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/g01_g02_g03_g07_g14_normal_impact_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/g04_g05_g06_oblique_impact_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/g08_sliding_sphere_test.cpp
  LIBS agridem::dem)

# Tests of the project as a whole (they read the source tree).
# No file of the project refers to a file outside the repository (instant).
agridem_add_test(project_outside_references_test SOURCES outside_references_test.cpp)

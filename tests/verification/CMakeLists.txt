# Verification cases with answers from outside the project (../shared/docs/verification.md).
# Each group of cases lists its sources in its own .cmake file.
include(${CMAKE_CURRENT_LIST_DIR}/contacts.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/bonds.cmake OPTIONAL)

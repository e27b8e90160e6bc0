# Speed is measured here, never asserted in a test. Each group lists its programs in its own
# .cmake file.
include(${CMAKE_CURRENT_LIST_DIR}/cases.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/bonded.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/output.cmake OPTIONAL)

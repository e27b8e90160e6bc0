# Verification cases with answers from outside the project: published closed forms and papers
# (docs/verification.md, docs/bonds.md "Verification", docs/machine.md for the pendulum).
# Each group of cases lists its sources in its own .cmake file.
include(${CMAKE_CURRENT_LIST_DIR}/contacts.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/bonds.cmake OPTIONAL)

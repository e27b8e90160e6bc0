# Bonded-particle models (Timoshenko beam and parallel bond) and the internode builder.
target_sources(agridem_dem PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/bond_compact.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bond_create.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bond_general.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bond_stage.cpp
  ${CMAKE_CURRENT_LIST_DIR}/specimen.cpp
  ${CMAKE_CURRENT_LIST_DIR}/specimen_tissue.cpp
)

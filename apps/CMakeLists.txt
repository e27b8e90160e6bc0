# apps: the only place that sees YAML and HDF5 (style.md §4).
#   agridem_io  scenario loading (YAML -> ScenarioDef), output (HDF5, XDMF, JSON, CSV), runner
#   agridem     the command-line program (CLI11)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_library(agridem_io
  units.cpp
  yaml_tree.cpp
  scenario_yaml.cpp
  output_h5.cpp
  output_files.cpp
  output_folder.cpp
  state_watch.cpp
  run_values.cpp
  run_profile.cpp
  runner.cpp
  mesh_report.cpp
)
add_library(agridem::io ALIAS agridem_io)
target_include_directories(agridem_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(agridem_io
  PUBLIC agridem::dem agridem::machine agridem::coupling
  PRIVATE yaml-cpp ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(agridem_io SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(agridem_io PRIVATE ${HDF5_DEFINITIONS})
agridem_set_warnings(agridem_io)

add_executable(agridem main.cpp)
target_link_libraries(agridem PRIVATE agridem_io)
target_include_directories(agridem SYSTEM PRIVATE ${CLI11_INCLUDE_DIR})
agridem_set_warnings(agridem)

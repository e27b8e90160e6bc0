# apps: the only place that sees YAML and HDF5 (docs/architecture.md).
#   agridem_io  scenario loading (YAML -> ScenarioDef), output (HDF5, XDMF, JSON, CSV), runner
#   agridem     the command-line program (CLI11)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_library(agridem_io
  units.cpp
  yaml_tree.cpp
  input_file.cpp
  set_option.cpp
  build_problem.cpp
  scenario_yaml.cpp
  part_mesh_yaml.cpp
  part_mesh.cpp
  output_h5.cpp
  output_files.cpp
  output_folder.cpp
  state_watch.cpp
  run_values.cpp
  run_profile.cpp
  runner.cpp
  run_prepare.cpp
  run_output.cpp
  run_measure.cpp
  cut_phases.cpp
  run_loop.cpp
  run_finish.cpp
  run_checkpoint.cpp
  resume.cpp
  progress.cpp
  stop_signal.cpp
  mesh_distance.cpp
  setup_check.cpp
  preview.cpp
  domain.cpp
  domain_yaml.cpp
  cut_phases_yaml.cpp
  mesh_report.cpp
  study.cpp
  study_h5.cpp
  study_exec.cpp
  study_plot.cpp
  sweep.cpp
)
add_library(agridem::io ALIAS agridem_io)
target_include_directories(agridem_io PUBLIC ${PROJECT_SOURCE_DIR})
# Threads: the result file's writer thread (apps/output_h5.h, writeInBackground).
find_package(Threads REQUIRED)
target_link_libraries(agridem_io
  PUBLIC agridem::dem agridem::machine agridem::coupling
  PRIVATE yaml-cpp Threads::Threads ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(agridem_io SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(agridem_io PRIVATE ${HDF5_DEFINITIONS})
agridem_set_warnings(agridem_io)
# The version a checkpoint names (apps/run_checkpoint.h).
set_source_files_properties(run_checkpoint.cpp PROPERTIES COMPILE_DEFINITIONS "AGRIDEM_VERSION=\"${PROJECT_VERSION}\"")
# agridem preview runs the project's drawing tool from the source tree.
set_source_files_properties(preview.cpp PROPERTIES
  COMPILE_DEFINITIONS "AGRIDEM_PREVIEW_TOOL=\"${PROJECT_SOURCE_DIR}/tools/preview.py\"")

# Parameter studies across machines (agridem sweep under mpirun) and calibration (NLopt): built
# when Debian's libopenmpi-dev and libnlopt-cxx-dev are found (tools/setup.sh installs them);
# without them agridem says what is missing when asked for those.
# The C API through the CXX component (the project enables C++ only); no C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_sources(agridem_io PRIVATE study_mpi.cpp)
  target_link_libraries(agridem_io PRIVATE MPI::MPI_CXX)
  target_compile_definitions(agridem_io PUBLIC AGRIDEM_HAVE_MPI=1)
  find_program(AGRIDEM_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
else()
  target_sources(agridem_io PRIVATE study_mpi_none.cpp)
  message(STATUS "agridem: MPI not found (libopenmpi-dev): agridem sweep runs on local jobs only")
endif()
find_path(NLOPT_INCLUDE_DIR nlopt.hpp)
find_library(NLOPT_LIBRARY nlopt)
if(NLOPT_INCLUDE_DIR AND NLOPT_LIBRARY)
  target_sources(agridem_io PRIVATE calibrate.cpp)
  target_include_directories(agridem_io SYSTEM PRIVATE ${NLOPT_INCLUDE_DIR})
  target_link_libraries(agridem_io PRIVATE ${NLOPT_LIBRARY})
  target_compile_definitions(agridem_io PUBLIC AGRIDEM_HAVE_NLOPT=1)
else()
  target_sources(agridem_io PRIVATE calibrate_none.cpp)
  message(STATUS "agridem: NLopt not found (libnlopt-cxx-dev): agridem calibrate is not built")
endif()

add_executable(agridem main.cpp)
target_link_libraries(agridem PRIVATE agridem_io)
target_include_directories(agridem SYSTEM PRIVATE ${CLI11_INCLUDE_DIR})
agridem_set_warnings(agridem)

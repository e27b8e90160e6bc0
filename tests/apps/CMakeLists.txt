# Tests of apps/: units, the scenario loader and its messages, the output files, the CLI, the
# smoke test over every file in scenarios/, and a new cutter against the study's blade.
agridem_add_test(apps_units_test SOURCES units_test.cpp LIBS agridem_io)
agridem_add_test(apps_scenario_yaml_test SOURCES scenario_yaml_test.cpp LIBS agridem_io)
agridem_add_test(apps_specimen_resolution_test SOURCES specimen_resolution_test.cpp LIBS agridem_io)
agridem_add_test(apps_output_test SOURCES output_test.cpp LIBS agridem_io)
agridem_add_test(apps_smoke_test SOURCES smoke_test.cpp LIBS agridem_io)
# The domain: solver.domain, the default box, removals counted, the stop (a few seconds).
agridem_add_test(apps_domain_test SOURCES domain_test.cpp LIBS agridem_io)
agridem_add_test(apps_cli_test SOURCES cli_test.cpp LIBS agridem_io)
target_compile_definitions(apps_cli_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>")
add_dependencies(apps_cli_test agridem)
# The serrated plate against the study's blade, two 10 ms Charpy cuts (about 6 s).
agridem_add_test(apps_new_cutter_test SOURCES new_cutter_test.cpp LIBS agridem_io)
# The Charpy arm's sweep against the gripper and the fixing unit (a few seconds).
agridem_add_test(apps_rig_clearance_test SOURCES rig_clearance_test.cpp LIBS agridem_io)
# The set-up check against closed forms: overlaps, clearances of sliding and hinged parts, the
# moment of contact, refused time settings, warnings (a few seconds).
agridem_add_test(apps_setup_check_test SOURCES setup_check_test.cpp LIBS agridem_io)
# Its distances (triangles, boxes, points inside and outside) against closed forms (instant).
agridem_add_test(apps_mesh_distance_test SOURCES mesh_distance_test.cpp LIBS agridem_io)
# agridem preview's PNG (skipped without matplotlib), check and run refusing (a few seconds).
agridem_add_test(apps_preview_test SOURCES preview_test.cpp LIBS agridem_io)
target_compile_definitions(apps_preview_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>")
add_dependencies(apps_preview_test agridem)
# A run killed with SIGKILL leaves a readable, consistent result file (a second or two).
find_package(HDF5 REQUIRED COMPONENTS CXX)
agridem_add_test(apps_kill_test SOURCES kill_test.cpp LIBS agridem_io ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(apps_kill_test SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(apps_kill_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>" ${HDF5_DEFINITIONS})
add_dependencies(apps_kill_test agridem)
# agridem resume: runs stopped at --steps, by Ctrl-C and by SIGKILL, resumed, bit-identical to
# the run never stopped; the folders it refuses (the Charpy cut over 1 ms: about 10 s in all).
agridem_add_test(apps_resume_test SOURCES resume_test.cpp LIBS agridem_io ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(apps_resume_test SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(apps_resume_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>" ${HDF5_DEFINITIONS})
add_dependencies(apps_resume_test agridem)
# Key-path overrides, study files, designs (fast, in-process).
agridem_add_test(apps_study_test SOURCES study_test.cpp LIBS agridem_io)
# agridem sweep and calibrate end to end on the Hertz impact study (about 10 s): --jobs 1,
# --jobs 2 and, when built with MPI, mpirun -np 2.
agridem_add_test(apps_study_cli_test SOURCES study_cli_test.cpp LIBS agridem_io)
target_compile_definitions(apps_study_cli_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>")
if(AGRIDEM_MPIEXEC)
  target_compile_definitions(apps_study_cli_test PRIVATE AGRIDEM_MPIEXEC="${AGRIDEM_MPIEXEC}")
endif()
add_dependencies(apps_study_cli_test agridem)
# The bending rig's catch floor under the supports and clear of the specimen (instant).
agridem_add_test(apps_bending_floor_test SOURCES bending_floor_test.cpp LIBS agridem_io)
# Output folders, the status and the watch of every number (docs/output.md): tiny runs of the
# program (a few seconds in all).
agridem_add_test(apps_reliability_test SOURCES reliability_test.cpp LIBS agridem_io)
target_compile_definitions(apps_reliability_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>")
add_dependencies(apps_reliability_test agridem)
# agridem mesh: surface area, units of --unit and --density, messages (runs the program).
agridem_add_test(apps_mesh_report_test SOURCES mesh_report_test.cpp LIBS agridem_io)
target_compile_definitions(apps_mesh_report_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>")
add_dependencies(apps_mesh_report_test agridem)
# Every "model.md §N" in the project names a section of docs/model.md (reads the source tree).
agridem_add_test(apps_model_citations_test SOURCES model_citations_test.cpp)
if(AGRIDEM_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Under AddressSanitizer's instrumentation GCC 12 reports -Wmaybe-uninitialized inside
  # libstdc++'s std::regex (a false positive); the plain build keeps the warning.
  target_compile_options(apps_model_citations_test PRIVATE -Wno-maybe-uninitialized)
endif()
# The progress line's rate against synthetic timings, its lines, the output schedule (instant).
agridem_add_test(apps_progress_test SOURCES progress_test.cpp LIBS agridem_io)
# SIGTERM honoured within a second in the set-up and the step loop; a pipe's progress lines
# (runs the program; a few seconds).
agridem_add_test(apps_stop_test SOURCES stop_test.cpp LIBS agridem_io)
target_compile_definitions(apps_stop_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>")
add_dependencies(apps_stop_test agridem)
# A NaN or infinity put into a wall, a bond or the ledger stops a whole run failed (in-process, a second).
agridem_add_test(apps_watch_run_test SOURCES watch_run_test.cpp LIBS agridem_io)
# Parts made of several meshes: the union against a pre-joined file, the inch OBJ blade example
# (a 3-step run), includes, messages (about 2 s).
agridem_add_test(apps_part_meshes_test SOURCES part_meshes_test.cpp LIBS agridem_io)
# Strict input (keys twice, a second document, `~` over an include, located filesystem errors,
# densities) and `--set key.path=value`: in-process and through the program (a second or two).
foreach(test strict_input set_override)
  agridem_add_test(apps_${test}_test SOURCES ${test}_test.cpp LIBS agridem_io)
  target_compile_definitions(apps_${test}_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>")
  add_dependencies(apps_${test}_test agridem)
endforeach()
# The cut's work by phase: a synthetic cut against its closed form and the test keys' messages
# (instant); the shipped Charpy cut and the full-pass end rule through a run (a few seconds).
agridem_add_test(apps_cut_phases_test SOURCES cut_phases_test.cpp LIBS agridem_io)
agridem_add_test(apps_cut_phases_run_test SOURCES cut_phases_run_test.cpp LIBS agridem_io)
# The calibrated set (docs/validation.md, "A calibrated set"): the scenarios load, the set reaches
# the bond types, the keys it rests on and their messages, 20 steps of the cut (a few seconds);
# the calibrated cut's 10 ms within 5 % of the measured 17.57 J (label slow).
agridem_add_test(apps_calibrated_scenario_test SOURCES calibrated_scenario_test.cpp LIBS agridem_io)
agridem_add_test(apps_calibrated_cut_slow_test SOURCES calibrated_cut_slow_test.cpp LIBS agridem_io LABELS slow)

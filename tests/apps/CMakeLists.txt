# Tests of apps/: units, the scenario loader and its messages, the output files, the CLI, the
# smoke test over every file in scenarios/, and a new cutter against the study's blade.
agridem_add_test(apps_units_test SOURCES units_test.cpp LIBS agridem_io)
agridem_add_test(apps_scenario_yaml_test SOURCES scenario_yaml_test.cpp LIBS agridem_io)
agridem_add_test(apps_output_test SOURCES output_test.cpp LIBS agridem_io)
agridem_add_test(apps_smoke_test SOURCES smoke_test.cpp LIBS agridem_io)
agridem_add_test(apps_cli_test SOURCES cli_test.cpp LIBS agridem_io)
target_compile_definitions(apps_cli_test PRIVATE AGRIDEM_CLI="$<TARGET_FILE:agridem>")
add_dependencies(apps_cli_test agridem)
# The serrated plate against the study's blade, two 10 ms Charpy cuts (about 6 s).
agridem_add_test(apps_new_cutter_test SOURCES new_cutter_test.cpp LIBS agridem_io)
# The Charpy arm's sweep against the gripper and the fixing unit (a few seconds).
agridem_add_test(apps_rig_clearance_test SOURCES rig_clearance_test.cpp LIBS agridem_io)
# The bending rig's catch floor under the supports and clear of the specimen (instant).
agridem_add_test(apps_bending_floor_test SOURCES bending_floor_test.cpp LIBS agridem_io)

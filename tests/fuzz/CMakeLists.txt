# The seeded fuzzer of scenario files and meshes (docs/fuzzing.md): mutants of scenarios/ and
# meshes/ read, checked and run a few steps in-process, a sample through `agridem check`.
# 600 mutants in 4 tests (about 21 s of CPU time in all in the Release build), as many under the
# sanitizers; the watchdog's limit of CPU time per mutant (s) is ten times higher there.
set(AGRIDEM_FUZZ_MUTANTS 600)
if(AGRIDEM_SANITIZE)
  set(AGRIDEM_FUZZ_WATCHDOG_S 100)
else()
  set(AGRIDEM_FUZZ_WATCHDOG_S 10)
endif()
find_package(Threads REQUIRED)
add_executable(fuzz_inputs_test fuzz_inputs_test.cpp fuzz_regressions_test.cpp fuzz_campaign.cpp fuzz_guard.cpp
                                mutant_verdict.cpp yaml_mutator.cpp mesh_mutator.cpp)
# Its own main (--seed N), so GTest::gtest without gtest_main.
target_link_libraries(fuzz_inputs_test PRIVATE agridem_io GTest::gtest Threads::Threads)
target_include_directories(fuzz_inputs_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fuzz_inputs_test PRIVATE AGRIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           AGRIDEM_CLI="$<TARGET_FILE:agridem>" AGRIDEM_FUZZ_MUTANTS=${AGRIDEM_FUZZ_MUTANTS}
                           AGRIDEM_FUZZ_WATCHDOG_S=${AGRIDEM_FUZZ_WATCHDOG_S})
agridem_set_warnings(fuzz_inputs_test)
add_dependencies(fuzz_inputs_test agridem)
if(AGRIDEM_SANITIZE)
  # assimp's own leak on some damaged files, suppressed (lsan_assimp.supp says why).
  gtest_discover_tests(fuzz_inputs_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT
                       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_assimp.supp")
else()
  gtest_discover_tests(fuzz_inputs_test DISCOVERY_TIMEOUT 60)
endif()

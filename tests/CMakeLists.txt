# GoogleTest suite. One folder per module; long cases carry the ctest label "slow"
# (run them with: ctest --test-dir build -L slow).
function(agridem_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  # Tests may include module-internal headers (Box2D's rule).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE AGRIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  agridem_set_warnings(${name})
  if(ARG_LABELS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(dem)
add_subdirectory(verification)
add_subdirectory(machine)
add_subdirectory(coupling)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
  # The seeded fuzzer of scenario files and meshes (docs/fuzzing.md).
  add_subdirectory(fuzz)
endif()
# pytest suite of python/agridem (needs the agridem program; skipped without Debian's modules).
add_subdirectory(python)
# The project's files refer only to the project (reads the source tree).
add_subdirectory(project)

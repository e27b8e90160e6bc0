# The pytest suite of the Python package python/agridem (docs/python.md): short real runs of the
# agridem program (a 2 ms Charpy cut, 2000 steps of bending), then agridem.load(), the plot
# helpers and tools/plot_results.py on them (about 20 s). It runs under Debian's python3, which
# sees the python3-* packages; without it, or without numpy, h5py, pandas, matplotlib or pytest,
# the test is skipped with a message naming what is missing (exit code 77).
find_program(AGRIDEM_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(AGRIDEM_DEBIAN_PYTHON3)
  add_test(NAME python_agridem_test
           COMMAND ${AGRIDEM_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py ${PROJECT_SOURCE_DIR}/python/tests)
else()
  add_test(NAME python_agridem_test
           COMMAND sh -c "echo 'SKIPPED: no python3 of Debian: install python3 and the modules of tools/setup.sh'; exit 77")
endif()
set_tests_properties(python_agridem_test PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 180
  ENVIRONMENT "AGRIDEM_CLI=$<TARGET_FILE:agridem>;PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")

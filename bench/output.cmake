# The result file's writer (bench/output_bench.cpp): a series row, a frame, a flush.
add_executable(agridem_bench_output ${CMAKE_CURRENT_LIST_DIR}/output_bench.cpp)
target_link_libraries(agridem_bench_output PRIVATE agridem::io benchmark::benchmark)
agridem_set_warnings(agridem_bench_output)

# The peers' benchmark cases run in agridem (bench/bench_case.cpp; compared by bench/vs_peers.sh)
# and micro-benchmarks of the contact law and of one step (bench/microbench.cpp).
add_executable(agridem_bench_case ${CMAKE_CURRENT_LIST_DIR}/bench_case.cpp)
target_link_libraries(agridem_bench_case PRIVATE agridem::dem agridem::machine)
agridem_set_warnings(agridem_bench_case)

add_executable(agridem_microbench ${CMAKE_CURRENT_LIST_DIR}/microbench.cpp)
target_link_libraries(agridem_microbench PRIVATE agridem::dem benchmark::benchmark)
agridem_set_warnings(agridem_microbench)

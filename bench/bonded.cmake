# The peers' "bonded" case (three-point bending of a bonded internode) run in agridem
# (bench/bonded_case.cpp; compared by bench/vs_peers.sh with YADE).
add_executable(agridem_bench_bonded ${CMAKE_CURRENT_LIST_DIR}/bonded_case.cpp)
target_link_libraries(agridem_bench_bonded PRIVATE agridem::dem agridem::machine)
agridem_set_warnings(agridem_bench_bonded)

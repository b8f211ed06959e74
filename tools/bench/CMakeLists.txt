# Benchmarks: programs that print figures (see tools/sixdof bench)

# MPC gain rows vs the online solve of eq. 12; gain-table generation time (DESIGN §8).
add_executable(sixdof-bench-mpc mpc_bench.cpp)
target_link_libraries(sixdof-bench-mpc PRIVATE sixdof_gaingen CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(sixdof-bench-mpc PRIVATE SIXDOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sixdof_warnings(sixdof-bench-mpc)

# The cost of one control cycle of the firmware App on the simulated platform, whole and by part:
# ns, and instructions under callgrind when valgrind is installed (see tools/sixdof bench cycle).
add_executable(sixdof-bench-cycle cycle_bench.cpp callgrind.cpp)
target_link_libraries(sixdof-bench-cycle PRIVATE sixdof_sim_board CLI11::CLI11 nlohmann_json::nlohmann_json)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _sixdof_build_type)
target_compile_definitions(sixdof-bench-cycle PRIVATE
  SIXDOF_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  SIXDOF_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_sixdof_build_type}}"
  SIXDOF_BINARY_DIR="${PROJECT_BINARY_DIR}")
sixdof_warnings(sixdof-bench-cycle)

# The bare timerfd/epoll loop the host benchmark compares sixdof-host with (tools/bench/host_bench.py).
add_executable(sixdof-bench-bare-loop bare_loop.cpp)
target_link_libraries(sixdof-bench-bare-loop PRIVATE sixdof_linux CLI11::CLI11)
sixdof_warnings(sixdof-bench-bare-loop)

# The state-to-rest re-target planner (platform/retarget_profile.hpp): ns per six-axis update, float and double.
add_executable(sixdof-bench-retarget retarget_bench.cpp)
target_link_libraries(sixdof-bench-retarget PRIVATE sixdof_platform CLI11::CLI11 nlohmann_json::nlohmann_json)
sixdof_warnings(sixdof-bench-retarget)

# QEMU's mps2-an386 (SIXDOF_BOARD=mps2-an386, the mps2-an386 preset): the firmware App on the simulated
# platform through the scripted scenario (ports/sim/board_scenario.hpp), run in qemu-system-arm by
# tests/target (compare_scenario.py: the same scenario on the host, the same states, the instructions
# per cycle). The start-up is the null board's (ports/null/startup.c: generic ARMv7-M).

# sixdof_board_image(<target>): <target> as an image of this board (cmake/board_image.cmake; tests/target
# links its canary with it).
include(board_image)
function(sixdof_board_image target)
  sixdof_link_board_image(${target} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/mps2.ld
                          ${PROJECT_SOURCE_DIR}/ports/null/startup.c)
endfunction()

add_executable(sixdof-mps2-an386 main.cpp)
target_link_libraries(sixdof-mps2-an386 PRIVATE sixdof_sim_board)
target_compile_definitions(sixdof-mps2-an386 PRIVATE EIGEN_NO_MALLOC)
# Not the core's warnings: the scenario drives the plant, which is double (-fsingle-precision-constant
# would change its constants).
sixdof_warnings(sixdof-mps2-an386)
sixdof_board_image(sixdof-mps2-an386)

# Cortex-M4 instructions of the re-target planner (retarget_bench.cpp): 64 six-axis plan_retarget updates.
add_executable(sixdof-mps2-retarget-bench retarget_bench.cpp)
target_link_libraries(sixdof-mps2-retarget-bench PRIVATE sixdof_platform)
target_compile_definitions(sixdof-mps2-retarget-bench PRIVATE EIGEN_NO_MALLOC)
sixdof_core_warnings(sixdof-mps2-retarget-bench)
sixdof_board_image(sixdof-mps2-retarget-bench)

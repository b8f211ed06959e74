include(cpputest)

# Core suites (platform/, firmware/, ports/sim/): they link only the core libraries they test and
# include nothing from tools/, so that they stay independent of the host tools (the default platform
# comes from the generated firmware configuration, tests/support/default_platform.hpp). The guard at
# the end of this file enforces it. Host-tool suites are the unit_tools_* runners. ports/sim
# (unit_sim_can, unit_plant), firmware/protocol (unit_protocol), tools/ade (unit_tools_ade) and
# tools/plant (unit_tools_plant) register their own.

sixdof_add_cpputest(unit_fixed LABEL unit
  SOURCES unit/test_fixed.cpp
  LIBS sixdof_platform)

sixdof_add_cpputest(unit_trajectory LABEL unit
  SOURCES unit/test_trajectory.cpp
  LIBS sixdof_platform)

sixdof_add_cpputest(unit_retarget_profile LABEL unit
  SOURCES unit/test_retarget_profile.cpp
  LIBS sixdof_platform)

sixdof_add_cpputest(unit_operator_frames LABEL unit
  SOURCES unit/test_operator_frames.cpp
  LIBS sixdof_platform)

# sixdof_firmware: for the default platform, read from the firmware configuration.
sixdof_add_cpputest(unit_kinematics LABEL unit
  SOURCES
    unit/test_kinematics.cpp
    unit/test_forward_kinematics.cpp
    unit/test_mpr_seed.cpp
  LIBS sixdof_platform sixdof_firmware)

sixdof_add_cpputest(unit_control LABEL unit
  SOURCES
    unit/test_mpc.cpp
    unit/test_gain_table.cpp
  LIBS sixdof_platform)

sixdof_add_cpputest(unit_firmware LABEL unit
  SOURCES unit/test_drive_master.cpp unit/test_supervisor.cpp unit/test_firmware_config.cpp
    unit/test_config_block.cpp
  LIBS sixdof_firmware)

sixdof_add_cpputest(integration_drives LABEL integration
  SOURCES integration/test_drive_bringup.cpp
  LIBS sixdof_sim_board)

# Its own executable: malloc, calloc and realloc are wrapped to count them.
sixdof_add_cpputest(unit_no_allocation LABEL unit
  SOURCES unit/test_no_allocation.cpp support/allocation_counter.cpp
  LIBS sixdof_sim_board)
target_link_options(unit_no_allocation PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)

# The Linux port (ports/linux): error frames, SocketCanBus without a CAN kernel, the candump log, the
# period statistics. It links the port alone (no tools/), so the guard below has nothing to say about it.
sixdof_add_cpputest(unit_linux_port LABEL unit
  SOURCES unit/test_linux_port.cpp
  LIBS sixdof_linux)

# The STM32F4 port's bxCAN1 driver on a fake register block (tests/support/fake_bxcan.hpp). The driver's
# source is compiled in here: ports/stm32f4/CMakeLists.txt is only configured for the stm32f4 board.
sixdof_add_cpputest(unit_stm32f4_bxcan LABEL unit
  SOURCES unit/test_bxcan.cpp ${PROJECT_SOURCE_DIR}/ports/stm32f4/bxcan.cpp
  LIBS sixdof_hal)

# The App's receive filters (the E-stop's a priority one) and how the bxCAN planner fits them.
sixdof_add_cpputest(unit_app_filters LABEL unit
  SOURCES unit/test_app_filters.cpp ${PROJECT_SOURCE_DIR}/ports/stm32f4/bxcan.cpp
  LIBS sixdof_firmware)

# ---- host-tool suites ------------------------------------------------------------------------------

# The platform-file reader, the MPR fitter and the outputs (tools/common).
sixdof_add_cpputest(unit_tools_common LABEL unit
  SOURCES
    unit/test_platform_config.cpp
    unit/test_mpr_fit.cpp
    unit/test_output_file.cpp
  LIBS sixdof_tools_common)

sixdof_add_cpputest(unit_tools_kin LABEL unit
  SOURCES unit/test_kin_cli.cpp
  LIBS sixdof_kin_cli)

sixdof_add_cpputest(unit_tools_gaingen LABEL unit
  SOURCES
    unit/test_mpc_gains.cpp
    unit/test_loop_margins.cpp
    unit/test_gain_table_io.cpp
    unit/test_scenario.cpp
  LIBS sixdof_gaingen)
target_compile_definitions(unit_tools_gaingen PRIVATE SIXDOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

sixdof_add_cpputest(unit_tools_configgen LABEL unit
  SOURCES unit/test_configgen.cpp
  LIBS sixdof_configgen)
target_compile_definitions(unit_tools_configgen PRIVATE SIXDOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

sixdof_add_cpputest(integration_closed_loop LABEL integration
  SOURCES integration/test_closed_loop.cpp
  LIBS sixdof_gaingen)
target_compile_definitions(integration_closed_loop PRIVATE SIXDOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The App on the host rig (tools/rig).
sixdof_add_cpputest(integration_app LABEL integration
  SOURCES integration/test_app.cpp integration/test_command_threats.cpp integration/test_operator.cpp
  LIBS sixdof_firmware_rig)

# The fault soak (test_fault_soak.cpp): an hour of simulated time of random commands and faults on the
# sim board, invariants every cycle; counts allocations like unit_no_allocation.
sixdof_add_cpputest(integration_fault_soak LABEL integration
  SOURCES integration/test_fault_soak.cpp support/allocation_counter.cpp
  LIBS sixdof_sim_board)
target_link_options(integration_fault_soak PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)

# The Linux programs' host-side code: sixdof-drivesim's fault schedule, sixdof-ctl's stream file and
# client (against the sim board), sixdof-host's image.
sixdof_add_cpputest(unit_tools_linux LABEL unit
  SOURCES unit/test_linux_tools.cpp unit/test_ctl_operator.cpp
  LIBS sixdof_drivesim sixdof_ctl sixdof_host_image)

# ---- guard: the core suites stay independent of the host tools -----------------------------------
# Each core runner may link only the core libraries (and CppUTest), and neither its sources nor the
# tests/support headers they include may include tools/ or toml++. Checked at every configure.
set(core_runners
  unit_fixed unit_trajectory unit_kinematics unit_control unit_firmware unit_protocol unit_sim_can
  unit_plant unit_sim_board unit_no_allocation integration_drives integration_fault_soak unit_app_filters)
set(core_libraries sixdof_platform sixdof_protocol sixdof_firmware sixdof_sim sixdof_sim_board CppUTest CppUTestExt)
string(REPLACE ";" ", " core_library_text "${core_libraries}")

# Appends to `out` the lines of `file` (and of the tests/support headers it includes) that include tools/ or toml.
function(sixdof_tool_includes file out)
  set(found "")  # a function sees its caller's variables: start empty
  file(STRINGS ${file} bad REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](tools/|toml)")
  foreach(line IN LISTS bad)
    list(APPEND found "${file}: ${line}")
  endforeach()
  file(STRINGS ${file} support REGEX "^[ \t]*#[ \t]*include[ \t]*\"tests/support/")
  foreach(line IN LISTS support)
    string(REGEX REPLACE ".*\"(tests/support/[^\"]+)\".*" "\\1" header "${line}")
    sixdof_tool_includes(${PROJECT_SOURCE_DIR}/${header} nested)
    list(APPEND found ${nested})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

foreach(runner IN LISTS core_runners)
  if(NOT TARGET ${runner})
    message(FATAL_ERROR "tests/CMakeLists.txt: core test runner ${runner} does not exist (renamed? update the list)")
  endif()
  get_target_property(libs ${runner} LINK_LIBRARIES)
  foreach(lib IN LISTS libs)
    if(NOT lib IN_LIST core_libraries)
      message(FATAL_ERROR "${runner} is a core test runner and links ${lib}; core runners link only "
                          "${core_library_text}. Tests of a host tool belong in a unit_tools_* runner.")
    endif()
  endforeach()
  get_target_property(sources ${runner} SOURCES)
  get_target_property(dir ${runner} SOURCE_DIR)
  foreach(source IN LISTS sources)
    cmake_path(ABSOLUTE_PATH source BASE_DIRECTORY ${dir})
    sixdof_tool_includes(${source} bad)
    if(bad)
      string(REPLACE ";" "\n  " bad "${bad}")
      message(FATAL_ERROR "${runner} is a core test runner and includes host-tool headers:\n  ${bad}\n"
                          "Core suites use tests/support/default_platform.hpp; tool tests belong in a unit_tools_* runner.")
    endif()
  endforeach()
endforeach()

# ---- the host tools under bad input (tests/tools/bad_input.py; README "Exit codes") -----------------
# One test per case file: the tools as processes, their exit codes, messages and untouched outputs.
file(GLOB bad_input_cases CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/cases_*.py)
foreach(file ${bad_input_cases})
  get_filename_component(area ${file} NAME_WE)
  string(REPLACE "cases_" "" area ${area})
  add_test(NAME tools_bad_input_${area}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/bad_input.py
      --tools $<TARGET_FILE_DIR:sixdof-gaingen> --source ${PROJECT_SOURCE_DIR} ${file})
  set_tests_properties(tools_bad_input_${area} PROPERTIES LABELS unit TIMEOUT 900)
endforeach()

# ---- fuzz targets: libFuzzer with clang (the fuzz preset), corpus replays otherwise (tests/fuzz/README.md)
add_subdirectory(fuzz)

# ---- static analysis: every header in one translation unit (tests/static)
add_subdirectory(static)

# ---- system tests (tests/system/README.md) ---------------------------------------------------------
# sixdof-host, sixdof-drivesim and sixdof-ctl as processes on vcan0, recorded with candump. They share
# the bus, so they run one at a time; tools/sixdof test runs the label once inside
# tests/system/with_vcan.sh (one boot of a VM where the kernel has no vcan). Without vcan0 a case exits
# 77: skipped.
foreach(case boot move estop drivesim_killed link_down sigterm killed malformed flood operator retarget)
  add_test(NAME system_${case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/system/system_test.py
      --tools $<TARGET_FILE_DIR:sixdof-host> --case ${case})
  set_tests_properties(system_${case} PROPERTIES LABELS system SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
endforeach()

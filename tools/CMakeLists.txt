# Host tools. Ordinary modern C++: the standard library, exceptions, CLI11, toml++, JSON.
add_library(sixdof_tools_common STATIC
  common/platform_config.cpp
  common/mpr_fit.cpp
  common/byte_files.cpp
  common/output_file.cpp)
target_link_libraries(sixdof_tools_common PUBLIC sixdof_platform tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
target_compile_definitions(sixdof_tools_common PUBLIC
  SIXDOF_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/firmware/config/default.toml")
sixdof_warnings(sixdof_tools_common)

add_library(sixdof_kin_cli STATIC kin/kin_cli.cpp kin/kin_arguments.cpp kin/kin_json.cpp kin/kin_bench.cpp)
target_link_libraries(sixdof_kin_cli PUBLIC sixdof_tools_common CLI11::CLI11)
sixdof_warnings(sixdof_kin_cli)

add_executable(sixdof-kin kin/main.cpp)
target_link_libraries(sixdof-kin PRIVATE sixdof_kin_cli)
sixdof_warnings(sixdof-kin)


add_subdirectory(ade)
add_subdirectory(plant)

# The closed loop on the host: scenarios, the simulation, its summary.
add_library(sixdof_closed_loop STATIC sim/scenario.cpp sim/closed_loop.cpp)
target_link_libraries(sixdof_closed_loop PUBLIC sixdof_tools_common sixdof_sim sixdof_plant_config)
sixdof_warnings(sixdof_closed_loop)

add_executable(sixdof-sim sim/main.cpp)
target_link_libraries(sixdof-sim PRIVATE sixdof_gaingen CLI11::CLI11)
sixdof_warnings(sixdof-sim)

# MPC gain rows, gain tables and the ADE tuner.
add_library(sixdof_gaingen STATIC gaingen/mpc_gains.cpp gaingen/gain_table_io.cpp gaingen/tune.cpp
            gaingen/loop_margins.cpp gaingen/comparison.cpp)
target_link_libraries(sixdof_gaingen PUBLIC sixdof_closed_loop sixdof_ade)
target_compile_definitions(sixdof_gaingen PRIVATE SIXDOF_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
  SIXDOF_VERSION_MINOR=${PROJECT_VERSION_MINOR} SIXDOF_VERSION_PATCH=${PROJECT_VERSION_PATCH})
sixdof_warnings(sixdof_gaingen)

add_executable(sixdof-gaingen gaingen/main.cpp)
target_link_libraries(sixdof-gaingen PRIVATE sixdof_gaingen CLI11::CLI11)
sixdof_warnings(sixdof-gaingen)
add_subdirectory(bench)

# The firmware App on the simulated platform with a supervisor node (tests, demo, benchmark).
add_library(sixdof_firmware_rig STATIC rig/firmware_rig.cpp)
target_link_libraries(sixdof_firmware_rig PUBLIC sixdof_sim_board)
target_include_directories(sixdof_firmware_rig PUBLIC ${PROJECT_SOURCE_DIR})
sixdof_warnings(sixdof_firmware_rig)

add_executable(sixdof-demo demo/main.cpp demo/paper_demo.cpp demo/firmware_demo.cpp demo/operator_demo.cpp
               demo/kinematics_demo.cpp)
target_link_libraries(sixdof-demo PRIVATE sixdof_gaingen sixdof_firmware_rig CLI11::CLI11)
target_compile_definitions(sixdof-demo PRIVATE SIXDOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
sixdof_warnings(sixdof-demo)

# The firmware configuration header from a platform file.
add_library(sixdof_configgen STATIC configgen/firmware_config_io.cpp)
target_link_libraries(sixdof_configgen PUBLIC sixdof_tools_common sixdof_firmware)
sixdof_warnings(sixdof_configgen)

add_executable(sixdof-configgen configgen/main.cpp)
target_link_libraries(sixdof-configgen PRIVATE sixdof_configgen CLI11::CLI11)
sixdof_warnings(sixdof-configgen)

# The Linux programs on SocketCAN (ports/linux): the firmware (sixdof-host), the simulated drives
# (sixdof-drivesim) and the supervising computer's client (sixdof-ctl).
add_library(sixdof_host_image STATIC host/host_image.cpp)
target_link_libraries(sixdof_host_image PUBLIC sixdof_configgen sixdof_gaingen)
sixdof_warnings(sixdof_host_image)

add_executable(sixdof-host host/main.cpp)
target_link_libraries(sixdof-host PRIVATE sixdof_host_image sixdof_linux CLI11::CLI11)
sixdof_warnings(sixdof-host)

add_library(sixdof_drivesim STATIC drivesim/fault_schedule.cpp)
target_include_directories(sixdof_drivesim PUBLIC ${PROJECT_SOURCE_DIR})
sixdof_warnings(sixdof_drivesim)

add_executable(sixdof-drivesim drivesim/main.cpp)
target_link_libraries(sixdof-drivesim PRIVATE sixdof_drivesim sixdof_configgen sixdof_plant_config sixdof_sim_board
  sixdof_linux CLI11::CLI11)
sixdof_warnings(sixdof-drivesim)

add_library(sixdof_ctl STATIC ctl/client.cpp)
target_link_libraries(sixdof_ctl PUBLIC sixdof_sim_board)
target_include_directories(sixdof_ctl PUBLIC ${PROJECT_SOURCE_DIR})
sixdof_warnings(sixdof_ctl)

add_executable(sixdof-ctl ctl/main.cpp)
target_link_libraries(sixdof-ctl PRIVATE sixdof_ctl sixdof_linux sixdof_tools_common CLI11::CLI11)
sixdof_warnings(sixdof-ctl)

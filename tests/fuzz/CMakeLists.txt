# libFuzzer targets and their corpus replays (tests/fuzz/README.md). With the fuzz preset (clang,
# SIXDOF_FUZZ=ON) each target is a libFuzzer executable fuzz_<name>, all of them behind the target
# fuzz_targets; otherwise (GCC: host, host-asan) each is a replay of tests/fuzz/corpus/<name>/ and
# tests/fuzz/regressions/<name>/, the CTest fuzz_replay_<name> (label fuzz).
option(SIXDOF_FUZZ "Build the fuzz targets as libFuzzer executables (clang)" OFF)

# name: the libraries it links; TOML targets also get the scratch folder (input_file.cpp).
set(fuzz_targets protocol drive_master sdo_server platform_toml scenario_toml tuning_toml plant_toml gain_table
                 mpr_table stream_csv)
set(fuzz_libs_protocol sixdof_sim_board)
set(fuzz_libs_drive_master sixdof_firmware)
set(fuzz_libs_sdo_server sixdof_sim)
set(fuzz_libs_platform_toml sixdof_tools_common)
set(fuzz_libs_scenario_toml sixdof_closed_loop)
set(fuzz_libs_tuning_toml sixdof_gaingen)
set(fuzz_libs_plant_toml sixdof_plant_config)
set(fuzz_libs_gain_table sixdof_platform)
set(fuzz_libs_mpr_table sixdof_tools_common)
set(fuzz_libs_stream_csv sixdof_ctl)

if(SIXDOF_FUZZ)
  add_custom_target(fuzz_targets)
endif()
foreach(name IN LISTS fuzz_targets)
  set(sources fuzz_${name}.cpp)
  if(name MATCHES "_toml$")
    list(APPEND sources input_file.cpp)
  endif()
  if(SIXDOF_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} ${sources})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_targets ${target})
  else()
    set(target fuzz_replay_${name})
    add_executable(${target} replay_main.cpp ${sources})
    add_test(NAME ${target} COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                                              ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(${target} PROPERTIES LABELS fuzz TIMEOUT 600)
  endif()
  target_link_libraries(${target} PRIVATE ${fuzz_libs_${name}})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE SIXDOF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  sixdof_warnings(${target})
endforeach()

# The seed corpora of the CAN targets, from a real bring-up (make_seeds.cpp); run by hand, not a test.
if(NOT SIXDOF_FUZZ)
  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE sixdof_sim_board)
  sixdof_warnings(fuzz_make_seeds)
endif()

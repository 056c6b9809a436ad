find_package(GTest REQUIRED)

add_executable(hexapod_tests
  sim/robot_spec_test.cpp
  sim/physics_test.cpp
  sim/pid_test.cpp
  sim/controller_set_test.cpp
  sim/gait_test.cpp
  sim/simulation_test.cpp
  sim/metrics_test.cpp
  sim/recorder_test.cpp
  sim/limb_rig_test.cpp
  sim/terrain_test.cpp
  experiments/limb_experiments_test.cpp
  experiments/terrain_suite_test.cpp
  cli/ranges_test.cpp
  cli/terrain_spec_test.cpp
  learn/lcnn_test.cpp
  evolve/optimizer_test.cpp
  api/lcnn_codec_test.cpp
  experiments/walk_comparison_test.cpp
  experiments/lcnn_walk_test.cpp
  experiments/function_optimization_test.cpp
  sim/training_data_test.cpp
  learn/trainer_test.cpp
  api/json_codec_test.cpp
  cli/joint_specs_test.cpp
  layering_test.cpp
)
target_link_libraries(hexapod_tests PRIVATE hexapod_cli GTest::gtest_main)
target_compile_definitions(hexapod_tests PRIVATE HEXAPOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hexapod_target_defaults(hexapod_tests)
include(GoogleTest)
gtest_discover_tests(hexapod_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The CLI as a user runs it: exit codes, outputs, bad input.
add_test(NAME cli_contract
         COMMAND ${CMAKE_COMMAND} -E env HEXAPOD=$<TARGET_FILE:hexapod>
                 bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_contract_test.sh)
set_tests_properties(cli_contract PROPERTIES TIMEOUT 900)

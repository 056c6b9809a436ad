set(version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/server/version.hpp)
add_custom_target(hexapod_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${version_header} -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${version_header}
  COMMENT "Stamping the build with the git commit")

add_library(hexapod_plot plot/plot.cpp)
hexapod_target_defaults(hexapod_plot)

add_library(hexapod_cli cli/progress.cpp cli/simulate_command.cpp cli/bench_command.cpp
                        cli/joint_specs.cpp cli/ranges.cpp cli/sweep_command.cpp
                        cli/step_response_command.cpp cli/terrain_spec.cpp
                        cli/terrain_suite_command.cpp cli/data_file.cpp cli/record_command.cpp
                        cli/train_command.cpp cli/study_command.cpp cli/compare_command.cpp
                        cli/evolve_command.cpp)
target_link_libraries(hexapod_cli PUBLIC hexapod_api hexapod_experiments hexapod_plot CLI11::CLI11
                                         OpenSSL::Crypto Threads::Threads)
target_include_directories(hexapod_cli PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(hexapod_cli hexapod_version)
hexapod_target_defaults(hexapod_cli)

add_executable(hexapod main.cpp)
target_link_libraries(hexapod PRIVATE hexapod_cli)
hexapod_target_defaults(hexapod)

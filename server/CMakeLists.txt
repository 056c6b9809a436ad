configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/server/version.hpp @ONLY)

add_library(hexapod_cli cli/progress.cpp cli/simulate_command.cpp cli/bench_command.cpp
                        cli/joint_specs.cpp)
target_link_libraries(hexapod_cli PUBLIC hexapod_api CLI11::CLI11 Threads::Threads)
target_include_directories(hexapod_cli PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
hexapod_target_defaults(hexapod_cli)

add_executable(hexapod main.cpp)
target_link_libraries(hexapod PRIVATE hexapod_cli)
hexapod_target_defaults(hexapod)

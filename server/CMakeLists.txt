# Beast (HTTP/WebSocket, header-only), spdlog (logs) and SQLite (the store) for the server and the
# server benchmark's clients.
find_package(Boost 1.81 REQUIRED CONFIG)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)

set(version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/server/version.hpp)
add_custom_target(hexapod_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${version_header} -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${version_header}
  COMMENT "Stamping the build with the git commit")

add_library(hexapod_plot plot/plot.cpp)
hexapod_target_defaults(hexapod_plot)

# The CLI's text formats and data files, shared by the subcommands and the job runners.
add_library(hexapod_cli_util cli/joint_specs.cpp cli/ranges.cpp cli/terrain_spec.cpp
                             cli/data_file.cpp)
target_link_libraries(hexapod_cli_util PUBLIC hexapod_api hexapod_experiments OpenSSL::Crypto)
hexapod_target_defaults(hexapod_cli_util)

# Batch jobs (docs/jobs.md): `hexapod run` and the server's JobManager call the same RunJob(); the
# subcommands share each kind's core with it.
add_library(hexapod_jobs jobs/job_runner.cpp jobs/job_support.cpp jobs/simulate_job.cpp
                         jobs/limb_jobs.cpp jobs/terrain_suite_job.cpp jobs/record_job.cpp
                         jobs/lcnn_jobs.cpp jobs/evolve_job.cpp jobs/remote.cpp)
target_link_libraries(hexapod_jobs PUBLIC hexapod_cli_util hexapod_api hexapod_experiments
                                          hexapod_plot Threads::Threads)
target_include_directories(hexapod_jobs PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(hexapod_jobs hexapod_version)
hexapod_target_defaults(hexapod_jobs)

add_library(hexapod_cli cli/progress.cpp cli/simulate_command.cpp cli/bench_command.cpp
                        cli/sweep_command.cpp cli/step_response_command.cpp
                        cli/terrain_suite_command.cpp cli/record_command.cpp
                        cli/train_command.cpp cli/study_command.cpp cli/compare_command.cpp
                        cli/evolve_command.cpp cli/run_command.cpp
                        cli/server_bench.cpp cli/walk_options.cpp cli/render_command.cpp
                        cli/render_bench.cpp)
target_link_libraries(hexapod_cli PUBLIC hexapod_jobs hexapod_api hexapod_experiments hexapod_plot
                                         hexapod_render CLI11::CLI11 OpenSSL::Crypto
                                         Threads::Threads Boost::headers)
target_include_directories(hexapod_cli PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(hexapod_cli hexapod_version)
hexapod_target_defaults(hexapod_cli)

# The server's MPI launch of sweep and evolve jobs (docs/cluster.md): a child process running a
# launcher's command line; no MPI library needed.
add_library(hexapod_mpi_launch mpi/mpi_launch.cpp)
target_link_libraries(hexapod_mpi_launch PUBLIC hexapod_jobs)
hexapod_target_defaults(hexapod_mpi_launch)

# The server (issue 6): Beast HTTP/WebSocket, SQLite store, sessions, jobs, models.
set(openapi_source ${CMAKE_CURRENT_BINARY_DIR}/generated/server/openapi_text.cpp)
add_custom_command(
  OUTPUT ${openapi_source}
  COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/api/openapi.yaml -DOUT=${openapi_source}
          -DNAME=OpenApiText -DNAMESPACE=hexapod::server -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/api/openapi.yaml ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding api/openapi.yaml"
  VERBATIM)
add_library(hexapod_server auth.cpp store.cpp http_util.cpp router.cpp websocket_session.cpp
                           http_session.cpp listener.cpp session_runner.cpp session_manager.cpp
                           model_library.cpp job_manager.cpp render_worker.cpp routes_system.cpp
                           routes_sessions.cpp routes_jobs.cpp routes_models.cpp server.cpp
                           ${openapi_source})
target_link_libraries(hexapod_server PUBLIC hexapod_api hexapod_jobs hexapod_render Boost::headers spdlog::spdlog
                                            SQLite::SQLite3 OpenSSL::Crypto Threads::Threads
                                            hexapod_mpi_launch)
target_include_directories(hexapod_server PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Beast asserts on some malformed input (notes/pitfalls.md): a client-facing build never has them.
target_compile_definitions(hexapod_server PRIVATE NDEBUG
                           HEXAPOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(hexapod_server hexapod_version)
hexapod_target_defaults(hexapod_server)

# Batch items on MPI ranks (docs/cluster.md): the only code that includes mpi.h, linked into the
# executable alone, so the libraries and test programs above never load libmpi. MPI starts only
# when an MPI launcher started the process; the deprecated C++ bindings stay out.
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(hexapod_mpi mpi/mpi_session.cpp)
target_link_libraries(hexapod_mpi PUBLIC hexapod_jobs PRIVATE MPI::MPI_CXX)
target_compile_definitions(hexapod_mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
hexapod_target_defaults(hexapod_mpi)

# serve lives with main: the CLI library stays below the server.
add_executable(hexapod main.cpp cli/serve_command.cpp cli/tokens_command.cpp)
target_link_libraries(hexapod PRIVATE hexapod_cli hexapod_server hexapod_mpi)
hexapod_target_defaults(hexapod)

# `cmake --install BUILD --prefix P`: P/bin/hexapod and the dashboard in P/share/hexapod/static,
# where an installed binary looks first (FindStaticRoot in server.cpp); docker/Dockerfile uses it.
# static/vendor/ (uPlot, git-ignored) comes from `npm run --prefix tools/node vendor`, which
# .ci/install-deps runs: an install without it would serve a dashboard that cannot plot.
include(GNUInstallDirs)
install(TARGETS hexapod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(CODE "
  if(NOT EXISTS \"${PROJECT_SOURCE_DIR}/static/vendor/uplot/uPlot.esm.js\")
    message(FATAL_ERROR \"static/vendor/uplot is missing: run .ci/install-deps (or npm run --prefix tools/node vendor) first\")
  endif()")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/static/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hexapod/static
        PATTERN ".*" EXCLUDE)

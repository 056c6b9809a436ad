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
  evolve/fitness_test.cpp
  experiments/robot_evolution_test.cpp
  api/evolution_codec_test.cpp
  api/lcnn_codec_test.cpp
  experiments/walk_comparison_test.cpp
  experiments/lcnn_walk_test.cpp
  experiments/evolved_robots_test.cpp
  experiments/function_optimization_test.cpp
  sim/training_data_test.cpp
  learn/trainer_test.cpp
  api/json_codec_test.cpp
  api/schema_test.cpp
  jobs/job_runner_test.cpp
  jobs/evolve_job_test.cpp
  jobs/remote_test.cpp
  cli/joint_specs_test.cpp
  layering_test.cpp
  server/server_parts_test.cpp
)
target_link_libraries(hexapod_tests PRIVATE hexapod_cli hexapod_server GTest::gtest_main)
target_compile_definitions(hexapod_tests PRIVATE HEXAPOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hexapod_target_defaults(hexapod_tests)
include(GoogleTest)
gtest_discover_tests(hexapod_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# sim/render (docs/render.md): scenes, cameras, the palette, real OSMesa frames (headless
# llvmpipe), JPEG decoded with TurboJPEG, PNG read back with libpng.
find_package(PNG REQUIRED)
add_executable(hexapod_render_tests render/scene_test.cpp render/camera_test.cpp
                                    render/palette_test.cpp render/codec_test.cpp
                                    render/renderer_test.cpp)
target_link_libraries(hexapod_render_tests PRIVATE hexapod_render GTest::gtest_main
                                                   PkgConfig::TURBOJPEG PNG::PNG
                                                   nlohmann_json::nlohmann_json)
target_compile_definitions(hexapod_render_tests PRIVATE HEXAPOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hexapod_target_defaults(hexapod_render_tests)
gtest_discover_tests(hexapod_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The CLI as a user runs it: exit codes, outputs, bad input.
add_test(NAME cli_contract
         COMMAND ${CMAKE_COMMAND} -E env HEXAPOD=$<TARGET_FILE:hexapod>
                 bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_contract_test.sh)
set_tests_properties(cli_contract PROPERTIES TIMEOUT 900)
# `hexapod run` on every docs/examples/jobs spec: results, artifacts, the CLI's numbers, bad specs.
add_test(NAME cli_jobs
         COMMAND ${CMAKE_COMMAND} -E env HEXAPOD=$<TARGET_FILE:hexapod>
                 bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/jobs_test.sh)
set_tests_properties(cli_jobs PROPERTIES TIMEOUT 900)
# MPI (docs/cluster.md): evolve, sweep and run on 3 ranks of OpenMPI's mpirun, on this machine,
# against the threaded runs; a killed worker rank; refusals.
add_test(NAME cli_mpi
         COMMAND ${CMAKE_COMMAND} -E env HEXAPOD=$<TARGET_FILE:hexapod>
                 bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_test.sh)
set_tests_properties(cli_mpi PROPERTIES TIMEOUT 600)

# The API description: api/openapi.yaml lints clean (Redocly CLI, installed into tools/node by
# .ci/install-deps), and the response checker the server tests use passes its self-test.
add_test(NAME api_openapi_lint
         COMMAND ${CMAKE_COMMAND} -E env REDOCLY_TELEMETRY=off REDOCLY_SUPPRESS_UPDATE_NOTICE=true
                 ${PROJECT_SOURCE_DIR}/tools/node/node_modules/.bin/redocly lint
                 --config ${PROJECT_SOURCE_DIR}/redocly.yaml ${PROJECT_SOURCE_DIR}/api/openapi.yaml)
add_test(NAME api_openapi_check
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server/openapi_check_test.py)
set_tests_properties(api_openapi_lint api_openapi_check PROPERTIES TIMEOUT 120)

# The server as clients use it: real HTTP and WebSocket clients (Debian's python3-requests and
# python3-websockets) against `hexapod serve` on 127.0.0.1, responses checked against openapi.yaml.
foreach(suite api auth persistence docs mpi)
  add_test(NAME server_${suite}
           COMMAND ${CMAKE_COMMAND} -E env HEXAPOD=$<TARGET_FILE:hexapod>
                   PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}/server PYTHONDONTWRITEBYTECODE=1
                   /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server/${suite}_test.py)
  set_tests_properties(server_${suite} PROPERTIES TIMEOUT 900)
endforeach()

# The dashboard in a real browser: playwright-core (tools/node) driving Debian's Chromium headless
# against `hexapod serve` on 127.0.0.1 with a fresh data directory; screenshots go to
# tests/e2e/ in the build tree. e2e_units checks the page's pure modules against api/schemas.
find_program(HEXAPOD_NODE node REQUIRED)
foreach(suite units dashboard frames jobs classroom)
  add_test(NAME e2e_${suite}
           COMMAND ${CMAKE_COMMAND} -E env HEXAPOD=$<TARGET_FILE:hexapod>
                   E2E_OUT=${CMAKE_CURRENT_BINARY_DIR}/e2e
                   ${HEXAPOD_NODE} --test --test-reporter=spec
                   ${CMAKE_CURRENT_SOURCE_DIR}/e2e/${suite}.test.mjs)
  set_tests_properties(e2e_${suite} PROPERTIES TIMEOUT 600)
endforeach()

# Classroom deployment (docs/teaching.md): `hexapod tokens` and its file in `serve --tokens`;
# docker/Dockerfile lints clean (dockerfilelint, tools/node); docker/compose.yaml agrees with the
# Dockerfile and serve, the entrypoint's flags (stub hexapod); `cmake --install` into a scratch
# prefix serves the dashboard from PREFIX/share/hexapod/static. docker/buildah-check.sh builds
# and runs the image itself (15-60 min, not in CI).
add_test(NAME cli_tokens
         COMMAND ${CMAKE_COMMAND} -E env HEXAPOD=$<TARGET_FILE:hexapod>
                 bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/tokens_test.sh)
add_test(NAME docker_lint COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker/lint_test.sh)
add_test(NAME docker_compose
         COMMAND ${CMAKE_COMMAND} -E env HEXAPOD=$<TARGET_FILE:hexapod> PYTHONDONTWRITEBYTECODE=1
                 /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docker/compose_test.py)
add_test(NAME install_tree
         COMMAND ${CMAKE_COMMAND} -E env BUILD_DIR=${CMAKE_BINARY_DIR}
                 bash ${CMAKE_CURRENT_SOURCE_DIR}/docker/install_test.sh)
set_tests_properties(cli_tokens docker_lint docker_compose install_tree PROPERTIES TIMEOUT 300)

# DESIGN.md §8: the C++ is clang-formatted (.clang-format).
add_test(NAME format_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_test.sh)

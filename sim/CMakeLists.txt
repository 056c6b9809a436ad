# sim/: pure, deterministic simulation; no sockets, no JSON. Dependencies point down only.

add_library(hexapod_model model/robot_spec.cpp)
target_link_libraries(hexapod_model PUBLIC Eigen3::Eigen)
hexapod_target_defaults(hexapod_model)

# The only module that includes <ode/ode.h>; its headers do not expose ODE types.
add_library(hexapod_physics physics/hexapod_world.cpp physics/limb_rig.cpp physics/terrain.cpp
                            physics/ode_support.cpp physics/robot_pose.cpp)
target_link_libraries(hexapod_physics PUBLIC hexapod_model PRIVATE PkgConfig::ODE)
hexapod_target_defaults(hexapod_physics)

# The network and its training: pure math on Eigen, below control (the LCNN controller runs it).
add_library(hexapod_learn learn/lcnn.cpp learn/trainer.cpp)
target_link_libraries(hexapod_learn PUBLIC hexapod_model Eigen3::Eigen)
hexapod_target_defaults(hexapod_learn)

add_library(hexapod_control control/pid.cpp control/controller_set.cpp control/lcnn_controller.cpp)
target_link_libraries(hexapod_control PUBLIC hexapod_model hexapod_learn)
hexapod_target_defaults(hexapod_control)

add_library(hexapod_gait gait/tripod_gait.cpp)
target_link_libraries(hexapod_gait PUBLIC hexapod_model hexapod_physics)
hexapod_target_defaults(hexapod_gait)

add_library(hexapod_engine engine/simulation.cpp engine/recorder.cpp engine/metrics.cpp
                           engine/telemetry.cpp
                           engine/training_data.cpp)
target_link_libraries(hexapod_engine PUBLIC hexapod_physics hexapod_control hexapod_gait)
hexapod_target_defaults(hexapod_engine)

# Optimisers (SPEC §7): pure math, below the job runners.
add_library(hexapod_evolve evolve/optimizer.cpp evolve/study_ga.cpp evolve/differential_evolution.cpp
                           evolve/cmaes.cpp evolve/fitness.cpp)
target_link_libraries(hexapod_evolve PUBLIC hexapod_model Eigen3::Eigen)
hexapod_target_defaults(hexapod_evolve)

# Job runners: pure functions of their spec (and seed), with progress callbacks and cancellation.
add_library(hexapod_experiments experiments/limb_experiments.cpp experiments/terrain_suite.cpp
                                experiments/walk_comparison.cpp experiments/function_optimization.cpp
                                experiments/parallel.cpp experiments/evaluator.cpp
                                experiments/robot_evolution.cpp)
target_link_libraries(hexapod_experiments PUBLIC hexapod_engine hexapod_evolve Threads::Threads)
hexapod_target_defaults(hexapod_experiments)

# Pictures: scenes from a simulation (pure), the renderer interface, the OSMesa renderer (the only
# module that includes GL), JPEG (TurboJPEG) and PNG (libpng) encoding. GLOBAL: tests decode too.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET GLOBAL osmesa)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET GLOBAL libturbojpeg)
find_package(PNG REQUIRED)
add_library(hexapod_render render/palette.cpp render/camera.cpp render/scene.cpp
                           render/null_renderer.cpp render/osmesa_renderer.cpp
                           render/image_codec.cpp)
target_link_libraries(hexapod_render PUBLIC hexapod_engine
                                     PRIVATE PkgConfig::OSMESA PkgConfig::TURBOJPEG PNG::PNG)
hexapod_target_defaults(hexapod_render)

cmake_minimum_required(VERSION 3.18)
project(seil VERSION 0.1.0 LANGUAGES C CXX)

# C++17 unless the caller asks for more: PyTorch 2.13 and later require C++20 of code that
# includes its headers (scripts/gpu/device_run.sh passes -DCMAKE_CXX_STANDARD=20 for them).
if(NOT DEFINED CMAKE_CXX_STANDARD)
  set(CMAKE_CXX_STANDARD 17)
endif()
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SEIL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEIL_BUILD_BENCH "Build the Google Benchmark programs" ON)
# scripts/sanitize.sh and scripts/fuzz.sh share one such build folder (docs/reliability.md).
option(SEIL_SANITIZE "Instrument every target with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SEIL_FUZZ "Also build the libFuzzer targets of fuzz/ (clang only; implies SEIL_SANITIZE)" OFF)
# The `seil` Python module (python/): not under the sanitizers, whose runtime would have to be
# preloaded into the interpreter.
option(SEIL_BUILD_PYTHON "Build the seil Python module (pybind11) and its pytest suite" ON)
if(SEIL_SANITIZE OR SEIL_FUZZ)
  set(SEIL_BUILD_PYTHON OFF)
endif()
if(SEIL_BUILD_PYTHON)
  # The static seil libraries are linked into the shared Python module as well as the programs.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)  # CRC-32 (checkpoints, demonstration files) and inflate
find_package(GIF REQUIRED)
find_package(Torch REQUIRED)
find_package(benchmark REQUIRED)  # the runner of `seil bench` and of the programs in bench/
find_package(Threads REQUIRED)
find_package(websocketpp REQUIRED)  # with standalone asio (libasio-dev): the policy server
find_package(msgpack REQUIRED CONFIG)  # msgpack-cxx: the policy server's messages
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TCMALLOC REQUIRED IMPORTED_TARGET libtcmalloc_minimal)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)     # the live window of `seil teleop`
pkg_check_modules(EVDEV REQUIRED IMPORTED_TARGET libevdev)  # gamepads for `seil teleop`

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

if(SEIL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SEIL_FUZZ needs clang (CC=clang CXX=clang++): libFuzzer comes with it")
  endif()
  set(SEIL_SANITIZE ON)
  # Coverage feedback for the fuzzers in every library; the test programs link without libFuzzer,
  # and the sanitizer runtime's no-op hooks then absorb the callbacks.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SEIL_SANITIZE)
  # Every finding is fatal, so that a test or a fuzz run cannot pass over one.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The allocator the programs link: tcmalloc (page faults are very expensive on the development
# machine, platform-facts.md), except under the sanitizers, whose own allocator finds the bugs.
add_library(seil_malloc INTERFACE)
if(NOT SEIL_SANITIZE)
  target_link_libraries(seil_malloc INTERFACE PkgConfig::TCMALLOC)
endif()

# seil_embed_files(TARGET NAMESPACE FUNCTION FILES...): compiles the files' text into TARGET, returned by
# NAMESPACE::FUNCTION() as a map from file name to text (cmake/embed_files.cmake), so that the program
# does not read them from the source tree; editing a file regenerates the source.
function(seil_embed_files target namespace function)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/embedded/${function}.cc)
  set(paths "")
  foreach(file IN LISTS ARGN)
    list(APPEND paths ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  endforeach()
  string(REPLACE ";" "|" joined "${paths}")
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DNAMESPACE=${namespace} -DFUNCTION=${function} "-DFILES=${joined}"
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${paths} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "Embedding the files of ${function}"
    VERBATIM)
  target_sources(${target} PRIVATE ${out})
endfunction()

# core: types shared by every module, and the process-wide concerns (interrupts, output
# folders, wall time); depends on nothing but Eigen.
add_library(seil_core
  src/seil/core/action.cc
  src/seil/core/atomic_file.cc
  src/seil/core/camera_frame.cc
  src/seil/core/environment.cc
  src/seil/core/cpu_info.cc
  src/seil/core/error.cc
  src/seil/core/interrupt.cc
  src/seil/core/isolated_call.cc
  src/seil/core/output_dir.cc
  src/seil/core/peak_memory.cc
  src/seil/core/pose.cc
)
target_include_directories(seil_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(seil_core PUBLIC Eigen3::Eigen)

# sim: MuJoCo scene, gripper, simulated depth cameras.
add_library(seil_sim
  src/seil/sim/camera_rig.cc
  src/seil/sim/config_json.cc
  src/seil/sim/depth_camera.cc
  src/seil/sim/gripper.cc
  src/seil/sim/mjcf_include.cc
  src/seil/sim/mjcf_scene.cc
  src/seil/sim/simulation.cc
)
target_link_libraries(seil_sim PUBLIC seil_core mujoco::mujoco nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
seil_embed_files(seil_sim seil::sim sim_mjcf_files src/seil/sim/table_scene.xml)

# render: headless OpenGL (EGL, falling back to OSMesa) pictures of a scene, for videos.
add_library(seil_render
  src/seil/render/gl_context.cc
  src/seil/render/scene_renderer.cc
)
# EGL and OSMesa are dlopen'ed, not linked: MuJoCo resolves GL through whichever platform library
# is globally visible, so the one not in use must stay out of the process (gl_context.h).
target_include_directories(seil_render PRIVATE ${EGL_INCLUDE_DIRS} ${OSMESA_INCLUDE_DIRS})
target_link_libraries(seil_render PUBLIC seil_core mujoco::mujoco PRIVATE ${CMAKE_DL_LIBS})

# tasks: one folder per task (scene objects, reset, success, expert), the registry, rollouts.
add_library(seil_tasks
  src/seil/tasks/block_in_bowl/block_in_bowl.cc
  src/seil/tasks/block_stacking/block_stacking.cc
  src/seil/tasks/drawer_opening/drawer_opening.cc
  src/seil/tasks/environment.cc
  src/seil/tasks/episode_workers.cc
  src/seil/tasks/objects.cc
  src/seil/tasks/placement.cc
  src/seil/tasks/registry.cc
  src/seil/tasks/rollout.cc
  src/seil/tasks/shoe_packing/shoe_packing.cc
  src/seil/tasks/task_scene.cc
  src/seil/tasks/trash_tidying/trash_tidying.cc
  src/seil/tasks/waypoint_expert.cc
)
target_link_libraries(seil_tasks PUBLIC seil_sim Threads::Threads)
# Each task's scene, tasks/<task>/<task>.xml (task_scene.h).
seil_embed_files(seil_tasks seil::tasks task_mjcf_files
  src/seil/tasks/block_in_bowl/block_in_bowl.xml
  src/seil/tasks/block_stacking/block_stacking.xml
  src/seil/tasks/drawer_opening/drawer_opening.xml
  src/seil/tasks/shoe_packing/shoe_packing.xml
  src/seil/tasks/trash_tidying/trash_tidying.xml
)

# obs: the projection Pi (cloud + robot state -> gripper-centred depth image).
add_library(seil_obs
  src/seil/obs/projection.cc
)
target_link_libraries(seil_obs PUBLIC seil_core)

# augment: Transition Simulation and SO(2) rotation augmentation.
add_library(seil_augment
  src/seil/augment/gripper_collision.cc
  src/seil/augment/held_object.cc
  src/seil/augment/rotation_augmentation.cc
  src/seil/augment/transition_simulation.cc
)
target_link_libraries(seil_augment PUBLIC seil_core)

# imageio: PNG and animated GIF files.
add_library(seil_imageio
  src/seil/imageio/depth_png.cc
  src/seil/imageio/gif_writer.cc
  src/seil/imageio/png_writer.cc
)
target_link_libraries(seil_imageio PUBLIC seil_core PRIVATE PNG::PNG GIF::GIF)

# viz: pictures for people: observation images with their actions, episode videos.
add_library(seil_viz
  src/seil/viz/episode_video.cc
  src/seil/viz/observation_picture.cc
)
target_link_libraries(seil_viz PUBLIC seil_imageio seil_render seil_sim PRIVATE fmt::fmt)

# data: demonstration files (HDF5, robomimic layout) and the training buffer.
add_library(seil_data
  src/seil/data/demo_file.cc
  src/seil/data/demo_upgrade.cc
  src/seil/data/file_checksum.cc
  src/seil/data/h5_chunks.cc
  src/seil/data/h5_handles.cc
  src/seil/data/json_file.cc
  src/seil/data/training_buffer.cc
)
# HDF5 is PUBLIC only so the data module's own test can edit files through h5_handles.h;
# the public header (demo_file.h) does not include hdf5.h.
target_include_directories(seil_data PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(seil_data PUBLIC seil_core seil_obs seil_augment nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES}
  PRIVATE ZLIB::ZLIB)

# sensors: real depth cameras: calibration files, depth -> world-frame cloud, fusion of N cameras
# with geometric robot removal, crop, voxels, outlier removal (nanoflann) and the synthetic floor;
# the recording format robots write.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
add_library(seil_sensors
  src/seil/sensors/calibration.cc
  src/seil/sensors/deprojection.cc
  src/seil/sensors/floor_fill.cc
  src/seil/sensors/neighbour_distances.cc
  src/seil/sensors/outlier_removal.cc
  src/seil/sensors/recording.cc
  src/seil/sensors/robot_removal.cc
  src/seil/sensors/sensor_fusion.cc
  src/seil/sensors/sensor_model.cc
  src/seil/sensors/simulated_recording.cc
  src/seil/sensors/synthetic_scene.cc
  src/seil/sensors/voxel_filter.cc
)
target_include_directories(seil_sensors PRIVATE ${NANOFLANN_INCLUDE_DIR})
# The neighbour search's inner loops take square roots of squared distances, never negative:
# without errno from sqrt they vectorise.
set_source_files_properties(src/seil/sensors/neighbour_distances.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_link_libraries(seil_sensors PUBLIC seil_data seil_imageio Threads::Threads PRIVATE fmt::fmt)

# nn: equivariant layers and the policies (libtorch appears only in nn/ and the modules above it).
add_library(seil_nn
  src/seil/nn/d4_layers.cc
  src/seil/nn/equivariant_diagnostics.cc
  src/seil/nn/field_norm_kernels.cc
  src/seil/nn/equivariant_policy.cc
  src/seil/nn/cnn_policy.cc
  src/seil/nn/implicit_policy.cc
  src/seil/nn/policy.cc
  src/seil/nn/precision.cc
  src/seil/nn/sampling.cc
  src/seil/nn/train_step.cc
)
target_link_libraries(seil_nn PUBLIC seil_core ${TORCH_LIBRARIES})
target_compile_options(seil_nn PUBLIC ${TORCH_CXX_FLAGS})

# eval: closed-loop evaluation, the robot-facing policy runner, a policy's fit on its data.
add_library(seil_eval
  src/seil/eval/evaluator.cc
  src/seil/eval/policy_fit.cc
  src/seil/eval/policy_runner.cc
)
target_link_libraries(seil_eval PUBLIC seil_nn seil_data seil_tasks)

# train: training settings and methods, the trainer, checkpoints, training diagnostics.
add_library(seil_train
  src/seil/train/archive_integrity.cc
  src/seil/train/checkpoint.cc
  src/seil/train/data_parallel.cc
  src/seil/train/methods.cc
  src/seil/train/run_files.cc
  src/seil/train/train_config.cc
  src/seil/train/trainer.cc
  src/seil/train/training_diagnostics.cc
)
target_link_libraries(seil_train PUBLIC seil_eval nlohmann_json::nlohmann_json PRIVATE fmt::fmt ZLIB::ZLIB)

# experiment: grids of training runs in child processes, their results, tables and plots.
add_library(seil_experiment
  src/seil/experiment/child_process.cc
  src/seil/experiment/experiment_run.cc
  src/seil/experiment/grid.cc
  src/seil/experiment/job_pool.cc
  src/seil/experiment/paper_results.cc
  src/seil/experiment/plots.cc
  src/seil/experiment/results.cc
  src/seil/experiment/slurm_backend.cc
)
target_link_libraries(seil_experiment PUBLIC seil_train spdlog::spdlog fmt::fmt)
target_compile_definitions(seil_experiment PRIVATE SEIL_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_experiment.py")

# serve: the policy server (websocket + msgpack, openpi's convention) and its client.
add_library(seil_serve
  src/seil/serve/messages.cc
  src/seil/serve/policy_client.cc
  src/seil/serve/policy_server.cc
  src/seil/serve/policy_service.cc
)
target_include_directories(seil_serve PRIVATE ${ASIO_INCLUDE_DIR})
# Standalone asio, not Boost's; msgpack-cxx without Boost (its optional Boost adaptors are unused).
target_compile_definitions(seil_serve PRIVATE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_ PUBLIC MSGPACK_NO_BOOST)
target_link_libraries(seil_serve PUBLIC seil_train seil_sensors PRIVATE websocketpp::websocketpp msgpackc-cxx
                      spdlog::spdlog Threads::Threads)

# perf: the pipeline benchmark behind `seil bench`.
add_library(seil_perf
  src/seil/perf/pipeline_bench.cc
  src/seil/perf/real_rig.cc
)
target_link_libraries(seil_perf PUBLIC seil_train seil_sensors seil_serve PRIVATE benchmark::benchmark fmt::fmt)

# teleop: demonstrations by hand. The recorder and the input devices need no window; the window
# (GLFW, MuJoCo's renderer) is a file of its own.
add_library(seil_teleop
  src/seil/teleop/gamepad.cc
  src/seil/teleop/input_event.cc
  src/seil/teleop/recorder.cc
  src/seil/teleop/window.cc
)
target_link_libraries(seil_teleop PUBLIC seil_tasks seil_obs seil_viz PRIVATE PkgConfig::GLFW PkgConfig::EVDEV fmt::fmt ${CMAKE_DL_LIBS})

# jobs: what each command does, as one library call (options in; files and a summary out).
add_library(seil_jobs
  src/seil/jobs/bench.cc
  src/seil/jobs/collect.cc
  src/seil/jobs/eval.cc
  src/seil/jobs/import.cc
  src/seil/jobs/inspect.cc
  src/seil/jobs/main_job.cc
  src/seil/jobs/serve.cc
  src/seil/jobs/teleop.cc
  src/seil/jobs/train.cc
)
target_link_libraries(seil_jobs PUBLIC seil_experiment seil_perf seil_serve seil_viz seil_teleop spdlog::spdlog fmt::fmt)

# The program: flags -> an options struct -> one library call.
add_executable(seil
  apps/bench_command.cc
  apps/collect_command.cc
  apps/config_command.cc
  apps/eval_command.cc
  apps/flag_checks.cc
  apps/experiment_command.cc
  apps/import_command.cc
  apps/inspect_command.cc
  apps/run_command.cc
  apps/seil.cpp
  apps/serve_command.cc
  apps/teleop_command.cc
  apps/train_command.cc
  apps/upgrade_command.cc
)
target_link_libraries(seil PRIVATE seil_jobs CLI11::CLI11 seil_malloc)
if(SEIL_SANITIZE)
  set_target_properties(seil PROPERTIES EXCLUDE_FROM_ALL ON)  # only the skipped apps_* tests run it
endif()

if(SEIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEIL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SEIL_BUILD_BENCH)
  add_subdirectory(bench)
  add_subdirectory(experiments/probes)
endif()
if(SEIL_FUZZ)
  add_subdirectory(fuzz)
endif()

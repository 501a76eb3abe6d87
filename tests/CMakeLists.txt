find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module file under test: seil_add_test(NAME LIBS...) builds NAME.cc.
# The statistical checks over 100 seeds (*Of100Seeds) carry the label "slow": a developer runs
# the rest alone with `ctest --test-dir build -LE slow`.
#
# Under SEIL_SANITIZE (scripts/sanitize.sh) the programs below are not built: they spend minutes
# training or rendering in libtorch, MuJoCo and Mesa, which are not instrumented, and would more
# than double the CI's time; the sanitizers see seil's share of that code through the fuzz
# targets and the other tests (docs/reliability.md).
set(SEIL_SANITIZE_SKIPPED_TESTS nn_equivariant_policy_test nn_equivariant_diagnostics_test nn_precision_test
    train_trainer_test eval_policy_fit_test apps_cli_test apps_experiment_test sim_scene_renderer_test
    apps_experiment_slurm_test train_data_parallel_test apps_reliability_test teleop_test
    serve_policy_server_test)
function(seil_add_test name)
  if(SEIL_SANITIZE AND name IN_LIST SEIL_SANITIZE_SKIPPED_TESTS)
    return()
  endif()
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main seil_malloc)
  target_compile_definitions(${name} PRIVATE SEIL_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-*Of100Seeds" PROPERTIES TIMEOUT 900)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "*Of100Seeds" PROPERTIES TIMEOUT 900 LABELS slow)
endfunction()

seil_add_test(core_action_test seil_core)
seil_add_test(core_atomic_file_test seil_core)
seil_add_test(core_camera_frame_test seil_core)
seil_add_test(core_cpu_info_test seil_core)
seil_add_test(core_isolated_call_test seil_core)
seil_add_test(sim_depth_camera_test seil_tasks)
seil_add_test(sim_gripper_test seil_tasks)
seil_add_test(sim_mjcf_include_test seil_sim)
seil_add_test(sim_mjcf_scene_test seil_sim)
seil_add_test(tasks_block_stacking_test seil_tasks)
seil_add_test(tasks_block_in_bowl_test seil_tasks)
seil_add_test(tasks_rollout_test seil_tasks)
seil_add_test(data_demo_file_test seil_data seil_tasks)
target_compile_definitions(data_demo_file_test PRIVATE SEIL_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus"
                                                       SEIL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
seil_add_test(data_file_checksum_test seil_data)
seil_add_test(data_demo_upgrade_test seil_data)
target_compile_definitions(data_demo_upgrade_test PRIVATE SEIL_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus"
                                                          SEIL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
seil_add_test(data_h5_chunks_test seil_data ZLIB::ZLIB)
seil_add_test(obs_projection_test seil_obs)
seil_add_test(imageio_test seil_imageio)
seil_add_test(imageio_depth_png_test seil_imageio)
seil_add_test(sensors_calibration_test seil_sensors)
seil_add_test(sensors_deprojection_test seil_sensors)
seil_add_test(sensors_neighbour_distances_test seil_sensors)
seil_add_test(sensors_outlier_removal_test seil_sensors)
seil_add_test(sensors_recording_test seil_sensors)
seil_add_test(sensors_robot_removal_test seil_sensors)
seil_add_test(sensors_sensor_fusion_test seil_sensors)
seil_add_test(sensors_sensor_model_test seil_sensors)
seil_add_test(sensors_voxel_filter_test seil_sensors)
seil_add_test(jobs_import_test seil_jobs)
seil_add_test(sim_scene_renderer_test seil_render seil_sim)
seil_add_test(apps_cli_test seil_jobs)
if(TARGET apps_cli_test)
  target_compile_definitions(apps_cli_test PRIVATE SEIL_BINARY="$<TARGET_FILE:seil>" SEIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(apps_cli_test seil)
endif()
seil_add_test(augment_transition_simulation_test seil_augment)
seil_add_test(augment_held_object_test seil_augment)
seil_add_test(augment_rotation_augmentation_test seil_augment seil_obs)
seil_add_test(data_training_buffer_test seil_data seil_tasks)
seil_add_test(data_json_fields_test seil_data)
seil_add_test(nn_d4_layers_test seil_nn)
seil_add_test(nn_equivariant_policy_test seil_nn)
seil_add_test(nn_equivariant_diagnostics_test seil_nn)
seil_add_test(nn_precision_test seil_nn)
seil_add_test(tasks_drawer_opening_test seil_tasks)
seil_add_test(tasks_shoe_packing_test seil_tasks)
seil_add_test(tasks_trash_tidying_test seil_tasks)
seil_add_test(tasks_task_scene_test seil_tasks)
seil_add_test(train_trainer_test seil_train)
if(TARGET train_trainer_test)
  target_compile_definitions(train_trainer_test PRIVATE SEIL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                                        SEIL_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus")
endif()
seil_add_test(eval_policy_fit_test seil_train)
seil_add_test(train_run_files_test seil_train)
seil_add_test(train_archive_integrity_test seil_train)
target_compile_definitions(train_archive_integrity_test PRIVATE SEIL_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus")
target_compile_definitions(train_run_files_test PRIVATE SEIL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
seil_add_test(experiment_grid_test seil_experiment)
target_compile_definitions(experiment_grid_test PRIVATE SEIL_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/experiments")
seil_add_test(apps_experiment_test seil_jobs)
if(TARGET apps_experiment_test)
  target_compile_definitions(apps_experiment_test PRIVATE SEIL_BINARY="$<TARGET_FILE:seil>")
  add_dependencies(apps_experiment_test seil)
endif()
# The recorder without a window, and `seil teleop` replaying input in a window under Xvfb.
seil_add_test(teleop_test seil_jobs)
if(TARGET teleop_test)
  target_compile_definitions(teleop_test PRIVATE SEIL_BINARY="$<TARGET_FILE:seil>")
  add_dependencies(teleop_test seil)
endif()
# Tests of whole seil commands: each a binary-driven program with SEIL_BINARY.
foreach(name apps_experiment_slurm_test train_data_parallel_test apps_reliability_test)
  if(name STREQUAL apps_experiment_slurm_test)
    seil_add_test(${name} seil_core)
  else()
    seil_add_test(${name} seil_train)
  endif()
  if(TARGET ${name})
    target_compile_definitions(${name} PRIVATE SEIL_BINARY="$<TARGET_FILE:seil>" SEIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} seil)
  endif()
endforeach()

# The policy server: messages, faults, many clients, the Python example client and `seil serve`.
seil_add_test(serve_messages_test seil_serve)
seil_add_test(serve_policy_server_test seil_serve)
if(TARGET serve_policy_server_test)
  target_compile_definitions(serve_policy_server_test PRIVATE SEIL_BINARY="$<TARGET_FILE:seil>"
                                                              SEIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(serve_policy_server_test seil)
endif()

# The diagnostics plot, on the committed diagnostics of the collapse probe; a missing run is a
# one-line error naming the file.
add_test(NAME scripts_plot_diagnostics
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/plot_diagnostics.py
                 --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/diagnostics.png
                 "seed 1=${PROJECT_SOURCE_DIR}/results/collapse_probe/field_norm/seed1"
                 "seed 1 reference=${PROJECT_SOURCE_DIR}/results/collapse_probe/reference_net/seed1")
add_test(NAME scripts_plot_diagnostics_missing_run
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/plot_diagnostics.py
                 --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/never.png "x=${CMAKE_CURRENT_BINARY_DIR}/no_such_run")
set_tests_properties(scripts_plot_diagnostics_missing_run PROPERTIES
                     PASS_REGULAR_EXPRESSION "no_such_run/diagnostics.jsonl: No such file")

# The experiment plots from a CSV that is not what seil writes: a one-line error naming the
# file, row, column and value (the whole command runs the script in apps_experiment_test).
add_test(NAME scripts_plot_experiment_bad_csv
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/plot_experiment.py ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_experiment)
set_tests_properties(scripts_plot_experiment_bad_csv PROPERTIES
                     PASS_REGULAR_EXPRESSION "bad_experiment/cells.csv: row 2, column 'demos': expected int, got 'ten'")

# The tree keeps the style of .clang-format (Debian's clang-format 14): run
# `clang-format -i $(git ls-files '*.h' '*.cc' '*.cpp')` after an edit.
file(GLOB_RECURSE seil_sources RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/*.h ${PROJECT_SOURCE_DIR}/src/*.cc ${PROJECT_SOURCE_DIR}/apps/*.h
     ${PROJECT_SOURCE_DIR}/apps/*.cc ${PROJECT_SOURCE_DIR}/apps/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.h
     ${PROJECT_SOURCE_DIR}/tests/*.cc ${PROJECT_SOURCE_DIR}/bench/*.cc
     ${PROJECT_SOURCE_DIR}/fuzz/*.h ${PROJECT_SOURCE_DIR}/fuzz/*.cc)
add_test(NAME style_clang_format COMMAND clang-format --dry-run --Werror ${seil_sources}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# libFuzzer targets (scripts/fuzz.sh TARGET SECONDS): each reads one kind of user file, and
# its seed corpus is corpus/TARGET/ (docs/reliability.md).
function(seil_add_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

seil_add_fuzzer(demo_file_fuzz seil_data)
seil_add_fuzzer(checkpoint_fuzz seil_train)
seil_add_fuzzer(train_config_fuzz seil_jobs)
seil_add_fuzzer(grid_fuzz seil_experiment)
seil_add_fuzzer(serve_message_fuzz seil_serve)

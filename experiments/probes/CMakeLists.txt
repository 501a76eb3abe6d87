# Research probes: programs that measured one question of docs/results.md, kept so that its
# figures can be reproduced; not benchmarks and not part of the seil program.

# A fixed-batch fit per network seed and head output (docs/results.md, "The training collapse").
add_executable(seil_collapse_probe collapse_probe.cc)
target_link_libraries(seil_collapse_probe PRIVATE seil_train seil_malloc)

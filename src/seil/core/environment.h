#pragma once
// Numbers that launchers hand a process through its environment (Slurm's SLURM_CPUS_PER_TASK,
// torchrun's RANK and WORLD_SIZE), read as strictly as flags are.
#include <optional>

namespace seil {

// The decimal integer in environment variable `name`, or nothing when it is unset. Throws
// seil::Error "NAME: expected an integer from LO to HI, got 'TEXT'" for anything else.
std::optional<int> environment_int(const char* name, int lo, int hi);

}  // namespace seil

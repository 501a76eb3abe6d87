#pragma once
// A clean stop on Ctrl-C or SIGTERM: the signal sets a flag instead of killing the process;
// long loops call throw_if_interrupted() between units of work, so destructors clean partial
// files up (no half-written file is left posing as complete). A second signal stops the
// process at once, killing the child processes it tracks.
#include <sys/types.h>

namespace seil {

void install_interrupt_handler();
bool interrupt_requested();
void throw_if_interrupted();
// Forgets a handled stop request, for a process that goes on after the stopped job (the Python
// module returns to the interpreter).
void clear_interrupt();
// The child processes a forced stop kills (start_process and poll_child / wait_child in
// experiment/child_process.h keep this list).
void track_child(pid_t pid);
void untrack_child(pid_t pid);

}  // namespace seil

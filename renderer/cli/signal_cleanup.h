// Ending a command by SIGINT, SIGTERM or SIGHUP without debris: the signals are blocked in every
// thread (the threads TBB and the image module start later inherit the mask) and taken by one
// thread of their own, which removes this process's temporaries (remove_own_temporaries: the
// hidden files and folders not committed yet), then ends the process by the same signal, so
// that the shell and job schedulers see what ended it.
#pragma once

namespace skinray::cli {

// Call first in main, before any other thread starts.
void clean_up_on_signals();

}  // namespace skinray::cli

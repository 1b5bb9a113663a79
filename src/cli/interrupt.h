// Ctrl-C and SIGTERM stop long commands between frames, so that their atomic outputs are
// abandoned (temporary files removed) instead of being left half written. The flag is the one
// piece of process-wide state in geomocap, and it lives in the command-line tool only: a signal
// handler can reach nothing else.
#pragma once

namespace geomocap::cli {

// Installs handlers for SIGINT and SIGTERM that set the flag (a second signal kills at once).
void InstallInterruptHandlers();

// True once SIGINT or SIGTERM arrived.
bool Interrupted();

}  // namespace geomocap::cli

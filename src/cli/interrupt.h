// Ctrl-C and SIGTERM stop long commands between frames, so that their atomic outputs are
// abandoned (temporary files removed) instead of being left half written. The flag is the one
// piece of process-wide state in the command-line tool (with core's table of temporary files,
// temporary_files.h): a signal handler can reach nothing else.
#pragma once

namespace geomocap::cli {

// Installs handlers for SIGINT and SIGTERM that set the flag. A second signal kills at once,
// after removing every temporary file this process made that still exists
// (RemoveTemporariesNow): the user insists, and still no partial file is left.
void InstallInterruptHandlers();

// True once SIGINT or SIGTERM arrived.
bool Interrupted();

}  // namespace geomocap::cli

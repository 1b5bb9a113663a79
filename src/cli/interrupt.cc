#include "interrupt.h"

#include <csignal>

#include "geomocap/core/temporary_files.h"

namespace geomocap::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void OnSignal(int signal_number) {
  if (g_interrupted != 0) {
    // Second signal: the user insists. The temporary files go first (no destructor runs once
    // the signal kills), then the default action, re-raised.
    RemoveTemporariesNow();
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  g_interrupted = 1;
}

}  // namespace

void InstallInterruptHandlers() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}

bool Interrupted() { return g_interrupted != 0; }

}  // namespace geomocap::cli

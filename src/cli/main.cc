#include <csignal>
#include <cstdio>

#include <opencv2/core/utils/logger.hpp>

#include "commands.h"
#include "interrupt.h"

#ifndef GEOMOCAP_VERSION
#define GEOMOCAP_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{"geomocap: markerless motion capture from silhouettes to animated skeletons"};
  app.set_version_flag("--version", std::string("geomocap ") + GEOMOCAP_VERSION);
  app.require_subcommand(1);
  geomocap::cli::Runner runner;
  geomocap::cli::AddFeaturesCommand(app, &runner);
  geomocap::cli::AddSynthCommand(app, &runner);
  geomocap::cli::AddEvalCommand(app, &runner);
  geomocap::cli::AddBatchCommand(app, &runner);
  geomocap::cli::AddLabelCommand(app, &runner);
  geomocap::cli::AddTrackCommand(app, &runner);
  geomocap::cli::AddTrack3dCommand(app, &runner);
  geomocap::cli::AddSegmentCommand(app, &runner);
  geomocap::cli::AddRetargetCommand(app, &runner);
  geomocap::cli::AddCaptureCommand(app, &runner);
  geomocap::cli::AddRoundtripCommand(app, &runner);
  geomocap::cli::AddCheckCommand(app, &runner);
  geomocap::cli::AddViewCommand(app, &runner);
  geomocap::cli::AddLiveCommand(app, &runner);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : geomocap::cli::kExitUsage;
  }
  if (!runner) return geomocap::cli::kExitUsage;
  // Every failure reaches the user as our own message naming the file or the frame; OpenCV's
  // warnings about the same failures would only repeat them less clearly.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  geomocap::cli::InstallInterruptHandlers();
  // A file-size limit (ulimit -f, a quota-like RLIMIT_FSIZE) must not kill us mid-write: with
  // SIGXFSZ ignored the write fails with EFBIG, the output reports "disk full or file too large"
  // naming the file, and its temporary file is removed like any failed output's.
  std::signal(SIGXFSZ, SIG_IGN);
  return runner();
}

#pragma once
/// Runs the rasor-cli binary of this build for the CLI tests.
#include <QProcess>
#include <QString>
#include <QStringList>

#include "common/test_paths.h"

namespace rasor::test {

/// Exit code (-1 timeout, -2 crash) and the decoded output of one run.
struct Run {
  int code = -1;
  QString out, err;
};

inline Run cli(const QStringList& args, int timeout_ms = 240000) {
  QProcess p;
  p.start(cliPath(), args);
  Run r;
  if (!p.waitForFinished(timeout_ms)) {
    p.kill();
    r.err = "timeout";
    return r;
  }
  r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2;
  r.out = QString::fromUtf8(p.readAllStandardOutput());
  r.err = QString::fromUtf8(p.readAllStandardError());
  return r;
}

}  // namespace rasor::test

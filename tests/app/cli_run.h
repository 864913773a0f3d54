#pragma once

// Running symphoto-cli (SP_CLI_PATH, defined per test target) from the app tests.
//
//   const sp::test::CliRun r = sp::test::RunCli({"acquire", "--scene", "plane"});
//   QVERIFY2(r.code == 0, qPrintable(r.err));

#include <QProcess>
#include <QString>
#include <QStringList>
#include <functional>

namespace sp::test {

struct CliRun {
  int code = -1;    // exit code; -1 when it crashed or did not finish in time
  QString out, err;  // stdout and stderr (with merged channels, all of it is in out)
};

// Runs symphoto-cli with `args`, its stdin at end of file (a prompt for Enter reads EOF), for
// at most `timeout_ms` (then it is killed). `setup` adjusts the process before it starts:
// environment, working directory, channel mode, the child's signals.
inline CliRun RunCli(const QStringList& args, int timeout_ms = 600000,
                     const std::function<void(QProcess&)>& setup = {}) {
  QProcess p;
  if (setup) setup(p);
  p.start(QStringLiteral(SP_CLI_PATH), args);
  p.closeWriteChannel();
  CliRun r;
  if (!p.waitForFinished(timeout_ms)) {
    p.kill();
    p.waitForFinished();
    return r;
  }
  r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
  r.out = QString::fromLocal8Bit(p.readAllStandardOutput());
  r.err = QString::fromLocal8Bit(p.readAllStandardError());
  return r;
}

}  // namespace sp::test

#pragma once

// The shared main of every Qt Test executable: fixes the random seeds and defaults the Qt
// platform to offscreen, so tests are repeatable and run without a display.
//
//   class TestScheduler : public QObject { Q_OBJECT private slots: void colours(); };
//   SP_TEST_MAIN(TestScheduler)
//   #include "test_scheduler.moc"

#include <QtTest/QtTest>
#include <cstdlib>
#include <string>

namespace sp::test {

// Seed for every random generator in the tests.
constexpr unsigned kSeed = 20061;

// A scratch directory under the build tree for files a test writes.
inline std::string ScratchDir(const std::string& name) {
  const char* bin = std::getenv("SP_BINARY_DIR");
  const std::string root = bin ? std::string(bin) : QDir::tempPath().toStdString();
  const std::string dir = root + "/test-scratch/" + name;
  QDir().mkpath(QString::fromStdString(dir));
  return dir;
}

// The repository root (set by CTest), for test data.
inline std::string SourceDir() {
  const char* src = std::getenv("SP_SOURCE_DIR");
  return src ? src : ".";
}

// True when the suite runs in CI (CI=true or CI=1), where every prerequisite that ./symphoto
// installs (Xvfb, the fake GigE camera, Qt's xcb platform) must be there.
inline bool InCi() {
  const char* ci = std::getenv("CI");
  return ci && (std::string(ci) == "true" || std::string(ci) == "1");
}

}  // namespace sp::test

// Skips the test for a missing prerequisite (`reason`, a std::string or const char*), or under
// CI, where ./symphoto has installed it, fails: a skip there would hide a broken set-up. CTest
// reports a Qt Test skip as skipped, not passed (SKIP_REGULAR_EXPRESSION in sp_add_test).
#define SP_SKIP_UNLESS_CI(reason)                                                     \
  do {                                                                                \
    const std::string sp_skip_reason_ = (reason);                                     \
    if (sp::test::InCi()) QFAIL(("prerequisite missing under CI: " + sp_skip_reason_).c_str()); \
    QSKIP(sp_skip_reason_.c_str());                                                   \
  } while (false)

#define SP_TEST_MAIN(TestClass)                                   \
  int main(int argc, char** argv) {                               \
    if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM"))            \
      qputenv("QT_QPA_PLATFORM", "offscreen");                    \
    std::srand(sp::test::kSeed);                                  \
    QCoreApplication app(argc, argv);                             \
    TestClass tc;                                                 \
    return QTest::qExec(&tc, argc, argv);                         \
  }

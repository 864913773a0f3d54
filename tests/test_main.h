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

}  // namespace sp::test

#define SP_TEST_MAIN(TestClass)                                   \
  int main(int argc, char** argv) {                               \
    if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM"))            \
      qputenv("QT_QPA_PLATFORM", "offscreen");                    \
    std::srand(sp::test::kSeed);                                  \
    QCoreApplication app(argc, argv);                             \
    TestClass tc;                                                 \
    return QTest::qExec(&tc, argc, argv);                         \
  }

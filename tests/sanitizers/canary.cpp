// Proof that a sanitizer build reports what it is meant to: each mode does one thing the
// sanitizer must report (CTest looks for the report), or the same thing done right (which must
// run silent). Built only in the asan and tsan presets.
//
//   sanitizer_canary race          two threads write one int without a lock   (TSan reports it)
//   sanitizer_canary posted-late   a posted functor reads what its poster writes
//                                  after posting                              (TSan reports it)
//   sanitizer_canary posted        the same, written before posting           (TSan is silent)
//   sanitizer_canary overflow      reads one past a heap array                (ASan reports it)
//   sanitizer_canary signed        overflows a signed int                    (UBSan reports it)

#include <QCoreApplication>
#include <QTimer>
#include <cstdio>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "ui/common/metatypes.h"

namespace {

volatile int sink = 0;

int Race() {
  int shared = 0;
  std::thread t([&shared] { shared = 1; });
  shared = 2;
  t.join();
  sink = shared;
  return 0;
}

// A worker posts a functor to an object of the main thread, then writes a value the functor
// reads: with `late`, after posting (a race the event queue does not order), else before.
int Posted(int argc, char** argv, bool late) {
  QCoreApplication app(argc, argv);
  QObject receiver;
  auto value = std::make_shared<std::vector<int>>(1, 0);
  std::thread worker([&receiver, value, late] {
    if (!late) (*value)[0] = 1;
    sp::ui::PostTo(&receiver, [value] {
      sink = (*value)[0];
      QCoreApplication::quit();
    });
    if (late) (*value)[0] = 1;
  });
  QTimer::singleShot(10000, &app, &QCoreApplication::quit);
  app.exec();
  worker.join();
  return 0;
}

int Overflow() {
  std::unique_ptr<int[]> a(new int[4]());
  sink = a[sink + 4];
  return 0;
}

int Signed() {
  int x = 2147483600 + sink;
  x += 100 + sink;
  sink = x;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const char* mode = argc > 1 ? argv[1] : "";
  if (!std::strcmp(mode, "race")) return Race();
  if (!std::strcmp(mode, "posted-late")) return Posted(argc, argv, true);
  if (!std::strcmp(mode, "posted")) return Posted(argc, argv, false);
  if (!std::strcmp(mode, "overflow")) return Overflow();
  if (!std::strcmp(mode, "signed")) return Signed();
  std::fprintf(stderr, "sanitizer_canary: unknown mode '%s'\n", mode);
  return 2;
}

#pragma once

// Helpers of the hw tests: processes they start and stop by PID (Xvfb, the fake GigE Vision
// camera), and running device calls off the GUI thread while it keeps its event loop.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QCoreApplication>
#include <QEventLoop>
#include <QGuiApplication>
#include <QMetaObject>
#include <QThread>
#include <QtTest/QtTest>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "hw/camera/aravis_camera.h"
#include "hw/screen/gui_thread.h"
#include "tests/test_main.h"

namespace sp::test {

// The full path of a program on PATH, or empty.
inline std::string FindProgram(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = p.find(':', start);
    const std::string dir =
        p.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const std::string full = (dir.empty() ? "." : dir) + "/" + name;
    if (::access(full.c_str(), X_OK) == 0) return full;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

// Starts `argv` as a child that dies with the test (PR_SET_PDEATHSIG), with its output
// discarded; `keep_fd` stays open in the child. Returns the PID, or -1.
inline pid_t Spawn(const std::vector<std::string>& argv, int keep_fd = -1) {
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(127);
  const int null = ::open("/dev/null", O_RDWR);
  ::dup2(null, 0);
  ::dup2(null, 1);
  ::dup2(null, 2);
  for (int fd = 3; fd < 1024; ++fd)
    if (fd != keep_fd) ::close(fd);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  ::execv(args[0], args.data());
  ::_exit(127);
}

// Stops a child by its PID and reaps it.
inline void Stop(pid_t& pid, int sig = SIGTERM) {
  if (pid <= 0) return;
  ::kill(pid, sig);
  int status = 0;
  for (int i = 0; i < 300; ++i) {  // up to 3 s, then force
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      pid = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  pid = -1;
}

// An X server with two screens by default (1280 x 800 and 1024 x 768, 24 bits, no Xinerama,
// so Qt sees one QScreen per screen), on a display number Xvfb picks itself (-displayfd),
// stopped by its PID.
class XvfbServer {
 public:
  ~XvfbServer() { Stop(pid_); }
  // False, with the reason, when Xvfb is not installed or does not start. `screens`: one
  // "WxHxD" per screen.
  bool Start(std::string* why,
             const std::vector<std::string>& screens = {"1280x800x24", "1024x768x24"}) {
    const std::string xvfb = FindProgram("Xvfb");
    if (xvfb.empty()) {
      *why = "Xvfb is not installed (apt-get install xvfb)";
      return false;
    }
    int fds[2];
    if (::pipe(fds) != 0) {
      *why = "cannot create a pipe for Xvfb";
      return false;
    }
    std::vector<std::string> args = {xvfb, "-displayfd", std::to_string(fds[1])};
    for (size_t i = 0; i < screens.size(); ++i)
      args.insert(args.end(), {"-screen", std::to_string(i), screens[i]});
    args.insert(args.end(), {"-nolisten", "tcp", "-noreset"});
    pid_ = Spawn(args, fds[1]);
    ::close(fds[1]);
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (std::chrono::steady_clock::now() < deadline) {
      if (::poll(&p, 1, 100) > 0) {
        char c = 0;
        const ssize_t r = ::read(fds[0], &c, 1);
        if (r <= 0) break;
        if (c == '\n') break;
        number += c;
      }
    }
    ::close(fds[0]);
    if (number.empty()) {
      Stop(pid_);
      *why = "Xvfb did not start";
      return false;
    }
    display_ = ":" + number;
    return true;
  }
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

// Points Qt at an X display (overriding the offscreen default of the test environment), with a
// private runtime directory so Qt does not complain.
inline void UseXDisplay(const std::string& display) {
  ::setenv("DISPLAY", display.c_str(), 1);
  ::setenv("QT_QPA_PLATFORM", "xcb", 1);
  if (!std::getenv("XDG_RUNTIME_DIR")) {
    const std::string dir = ScratchDir("xdg-runtime-" + std::to_string(::getpid()));
    ::chmod(dir.c_str(), 0700);  // Qt insists on a private runtime directory
    ::setenv("XDG_RUNTIME_DIR", dir.c_str(), 1);
  }
}

// arv-fake-gv-camera-0.8 on 127.0.0.1 with a serial of its own, so that the test opens its
// own instance ("Aravis-Fake-<serial>").
class FakeGvCamera {
 public:
  ~FakeGvCamera() { Kill(); }
  std::string id() const { return "Aravis-Fake-" + serial_; }
  // Starts the camera and waits until Aravis discovers it. The GigE Vision port on 127.0.0.1
  // takes one camera at a time: if another one holds it, retry for a while.
  bool Start(std::string* why) {
    const std::string program = FindProgram("arv-fake-gv-camera-0.8");
    if (program.empty()) {
      *why = "arv-fake-gv-camera-0.8 is not installed (apt-get install aravis-tools)";
      return false;
    }
    serial_ = "SP" + std::to_string(::getpid());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      pid_ = Spawn({program, "-i", "127.0.0.1", "-s", serial_});
      for (int i = 0; i < 50; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {  // exited: the port is taken
          pid_ = -1;
          break;
        }
        for (const sp::hw::CameraInfo& c : sp::hw::ListAravisCameras())
          if (c.id == id()) return true;
      }
      Stop(pid_);
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    *why = "the fake GigE Vision camera did not come up on 127.0.0.1 (is another one running?)";
    return false;
  }
  // Kills it abruptly, like pulling its cable.
  void Kill() { Stop(pid_, SIGKILL); }
  // Powers it up again without looking for it (whoever reconnects does; two threads running
  // Aravis' discovery at once is asking for trouble). False if it exits at once.
  bool Restart() {
    pid_ = Spawn(
        {FindProgram("arv-fake-gv-camera-0.8"), "-i", "127.0.0.1", "-s", serial_});
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) pid_ = -1;
    return pid_ > 0;
  }

 private:
  pid_t pid_ = -1;
  std::string serial_;
};

// Runs `fn` off the GUI thread while it runs an event loop, as the engine's thread and the GUI
// thread do in the application.
using sp::hw::RunOffGuiThread;

// Why the X tests skip (empty when they have an X server).
inline std::string& X11SkipReason() {
  static std::string reason;
  return reason;
}

// The main of a test that needs a real X server: starts an Xvfb with `screens` (stopped by its
// PID when the test ends), points Qt's xcb platform at it and runs the tests of `Test` under an
// `App` (QGuiApplication, or QApplication for widgets). Without Xvfb the tests run on the
// offscreen platform and should skip with SP_SKIP_UNLESS_CI(sp::test::X11SkipReason()) (a
// failure under CI).
template <typename App, typename Test>
int RunX11Test(int argc, char** argv,
               const std::vector<std::string>& screens = {"1280x800x24", "1024x768x24"}) {
  XvfbServer xvfb;
  std::string why;
  if (xvfb.Start(&why, screens)) {
    UseXDisplay(xvfb.display());
  } else {
    qputenv("QT_QPA_PLATFORM", "offscreen");
    X11SkipReason() = why;
  }
  std::srand(kSeed);
  App app(argc, argv);
  Test tc;
  return QTest::qExec(&tc, argc, argv);
}

}  // namespace sp::test

// RunX11Test on the two default screens, under a QGuiApplication.
#define SP_X11_TEST_MAIN(TestClass)                                      \
  int main(int argc, char** argv) {                                      \
    return sp::test::RunX11Test<QGuiApplication, TestClass>(argc, argv); \
  }

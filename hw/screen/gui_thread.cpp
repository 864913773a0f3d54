#include "hw/screen/gui_thread.h"

#include <QCoreApplication>
#include <QEventLoop>
#include <QGuiApplication>
#include <QMetaObject>
#include <QThread>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "hw/device_error.h"

namespace sp::hw {

bool OnGuiThread() {
  QCoreApplication* app = QCoreApplication::instance();
  return app && qobject_cast<QGuiApplication*>(app) && QThread::currentThread() == app->thread();
}

void RequireGuiApplication(const std::string& who) {
  if (!qobject_cast<QGuiApplication*>(QCoreApplication::instance()))
    throw std::logic_error(who + " needs a QGuiApplication (create one before opening it)");
}

void RunOnGuiThread(const std::function<void()>& fn, int timeout_ms, const std::string& who) {
  RequireGuiApplication(who);
  if (OnGuiThread()) {
    fn();
    return;
  }
  struct State {
    std::mutex mutex;
    std::condition_variable done_cv;
    bool done = false;
    std::exception_ptr error;
  };
  auto state = std::make_shared<State>();
  QMetaObject::invokeMethod(
      QCoreApplication::instance(),
      [state, fn] {
        std::exception_ptr error;
        try {
          fn();
        } catch (...) {
          error = std::current_exception();
        }
        {
          std::lock_guard<std::mutex> lock(state->mutex);
          state->done = true;
          state->error = error;
        }
        state->done_cv.notify_all();
      },
      Qt::QueuedConnection);
  std::unique_lock<std::mutex> lock(state->mutex);
  if (!state->done_cv.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                               [&] { return state->done; }))
    throw DeviceError(core::FaultKind::kTimeout, who,
                      who + ": the GUI thread did not respond within " +
                          std::to_string(timeout_ms) +
                          " ms; its event loop must keep running while devices are used");
  if (state->error) std::rethrow_exception(state->error);
}

void RunOffGuiThread(const std::function<void()>& fn) {
  std::exception_ptr error;
  QEventLoop loop;
  std::thread worker([&] {
    try {
      fn();
    } catch (...) {
      error = std::current_exception();
    }
    QMetaObject::invokeMethod(&loop, "quit", Qt::QueuedConnection);
  });
  loop.exec();
  worker.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace sp::hw

#pragma once

#include <QMetaType>
#include <QObject>
#include <memory>
#include <type_traits>
#include <utility>

#include "core/engine/acquisition.h"
#include "core/run/capture_tap.h"
#include "core/run/run_controller.h"
#include "core/tensor/hierarchical_tensor.h"
#include "ui/session/acquisition_source.h"

// The immutable values that travel in the ui layer's signals. Declared once here so that
// signals, QSignalSpy and queued connections all know them.
Q_DECLARE_METATYPE(sp::core::LevelStats)
Q_DECLARE_METATYPE(sp::core::RunProgress)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::core::CaptureFrame>)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::core::RunOutcome>)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::ui::AcquisitionSource>)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::core::HierarchicalTensor>)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::core::Image>)
Q_DECLARE_METATYPE(sp::core::FaultEvent)
Q_DECLARE_METATYPE(sp::core::StorageStatus)

#if defined(__SANITIZE_THREAD__)
#define SP_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SP_TSAN 1
#endif
#endif
#if SP_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace sp::ui {

// Registers the types above with Qt's meta-type system (idempotent). GUI thread, before the
// first queued connection that carries them.
void RegisterMetaTypes();

#if SP_TSAN
namespace detail {
// A posted functor that first acquires what its poster released on `context`. A named type, not
// a lambda inside PostTo, so that the functor's frames do not match tsan.supp's PostTo line.
template <class G>
struct PostedCall {
  QObject* context;
  G g;
  void operator()() {
    __tsan_acquire(context);
    g();
  }
};
}  // namespace detail
#endif

// Runs `f` on the thread of `context` through its event queue (a queued call). Dropped if
// `context` is destroyed first. Any thread. What the posting thread wrote before the call
// happens before `f` runs; under ThreadSanitizer, which cannot see Qt's event queue lock (a
// futex inside Qt), that edge is declared on `context` (tests/sanitizers/tsan.supp).
template <class F>
void PostTo(QObject* context, F&& f) {
#if SP_TSAN
  detail::PostedCall<std::decay_t<F>> posted{context, std::forward<F>(f)};
  __tsan_release(context);
  QMetaObject::invokeMethod(context, std::move(posted), Qt::QueuedConnection);
#else
  QMetaObject::invokeMethod(context, std::forward<F>(f), Qt::QueuedConnection);
#endif
}

}  // namespace sp::ui

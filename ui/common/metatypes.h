#pragma once

#include <QMetaType>
#include <QObject>
#include <memory>
#include <utility>

#include "core/engine/acquisition.h"
#include "core/tensor/hierarchical_tensor.h"
#include "ui/session/acquisition_source.h"
#include "ui/session/capture_tap.h"
#include "ui/session/run_controller.h"

// The immutable values that travel in the ui layer's signals. Declared once here so that
// signals, QSignalSpy and queued connections all know them.
Q_DECLARE_METATYPE(sp::core::LevelStats)
Q_DECLARE_METATYPE(sp::ui::RunProgress)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::ui::CaptureFrame>)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::ui::RunOutcome>)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::ui::AcquisitionSource>)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::core::HierarchicalTensor>)
Q_DECLARE_METATYPE(std::shared_ptr<const sp::core::Image>)

namespace sp::ui {

// Registers the types above with Qt's meta-type system (idempotent). GUI thread, before the
// first queued connection that carries them.
void RegisterMetaTypes();

// Runs `f` on the thread of `context` through its event queue (a queued call). Dropped if
// `context` is destroyed first. Any thread.
template <class F>
void PostTo(QObject* context, F&& f) {
  QMetaObject::invokeMethod(context, std::forward<F>(f), Qt::QueuedConnection);
}

}  // namespace sp::ui

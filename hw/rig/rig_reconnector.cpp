#include "hw/rig/rig_reconnector.h"

#include <QGuiApplication>
#include <QMetaObject>
#include <stdexcept>
#include <thread>
#include <utility>

#include "hw/device_error.h"
#include "hw/screen/gui_thread.h"

namespace sp::hw {

namespace {

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// OpenCamera from the engine's thread. A screen grab lives on the GUI thread: it is opened
// there, and destroyed there when its last owner lets go.
std::shared_ptr<Camera> OpenCameraFromWorker(const std::string& id, int timeout_ms) {
  if (!StartsWith(id, "screen:") || OnGuiThread()) return std::shared_ptr<Camera>(OpenCamera(id));
  auto slot = std::make_shared<std::shared_ptr<Camera>>();
  RunOnGuiThread(
      [slot, id] {
        *slot = std::shared_ptr<Camera>(OpenCamera(id).release(), [](Camera* c) {
          if (OnGuiThread())
            delete c;
          else
            QMetaObject::invokeMethod(
                qGuiApp, [c] { delete c; }, Qt::QueuedConnection);
        });
      },
      timeout_ms, "camera '" + id + "'");
  return *slot;
}

}  // namespace

RigReconnector::RigReconnector(Rig& rig, RigReconnectOptions options)
    : rig_(rig), options_(std::move(options)) {
  if (options_.camera_id.empty()) options_.camera_id = rig_.camera()->info().id;
  if (!options_.projector.screen.empty()) options_.projector.Check();
}

RigReconnector::~RigReconnector() {
  for (std::thread& t : reapers_)
    if (t.joinable()) t.join();
}

void RigReconnector::operator()(const core::DeviceFault& fault) {
  const std::string& device = fault.device();
  const bool camera_lost = !rig_.camera()->connected();
  const bool projector_lost = !rig_.projector()->connected();
  const bool camera = StartsWith(device, "camera") || camera_lost;
  const bool projector =
      StartsWith(device, "projector") || StartsWith(device, "screen") || projector_lost;

  if (projector && (projector_lost || fault.kind() == core::FaultKind::kDisconnected)) {
    std::shared_ptr<Projector> p;
    if (options_.open_projector)
      p = options_.open_projector();
    else if (!options_.projector.screen.empty())
      p = OpenScreenProjector(options_.projector, options_.gui_timeout_ms);
    if (p) {
      p->set_settle_ms(rig_.projector()->settle_ms());
      retired_.push_back(rig_.projector());
      rig_.SetProjector(std::move(p));
      ++projectors_reopened_;
    }
  }
  if (!camera) return;
  if (camera_lost || fault.kind() == core::FaultKind::kDisconnected) {
    std::shared_ptr<Camera> c =
        options_.open_camera ? options_.open_camera()
                             : OpenCameraFromWorker(options_.camera_id, options_.gui_timeout_ms);
    std::shared_ptr<Camera> old = rig_.camera();
    rig_.SetCamera(std::move(c));
    ++cameras_reopened_;
    // A dead GigE camera's object takes seconds to let go (Aravis waits for the lost device's
    // answers); the acquisition does not wait for that. A screen grab belongs to the GUI
    // thread: it is kept, like a replaced projector.
    if (old->info().backend == "screen-grab")
      retired_cameras_.push_back(std::move(old));
    else
      reapers_.emplace_back([dead = std::move(old)]() mutable { dead.reset(); });
  } else if (fault.kind() == core::FaultKind::kConfiguration) {
    rig_.SetCamera(rig_.camera());  // the rig's settings again (pixel format, gain)
  }
}

}  // namespace sp::hw

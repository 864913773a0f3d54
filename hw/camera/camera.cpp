#include "hw/camera/camera.h"

#include <memory>
#include <stdexcept>

#include "core/base/format.h"
#include "core/lab/scenes.h"
#include "hw/camera/aravis_camera.h"
#include "hw/camera/screen_grab_camera.h"
#include "hw/camera/virtual_camera.h"
#include "hw/projector/virtual_projector.h"
#include "hw/screen/gui_thread.h"
#include "hw/screen/screens.h"

namespace sp::hw {

namespace {

constexpr const char* kVirtualScene = "groove-textured";
constexpr int kVirtualSize = 64;

std::string Joined(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a + " " + b;
}

std::string Available(const std::vector<CameraInfo>& cameras) {
  std::string out;
  for (const CameraInfo& c : cameras) out += (out.empty() ? "" : ", ") + c.id;
  return out.empty() ? "none" : out;
}

std::unique_ptr<Camera> OpenVirtual(const std::string& scene_name) {
  core::SceneOptions so;
  so.width = kVirtualSize;
  so.height = kVirtualSize;
  so.channels = 1;
  std::shared_ptr<const core::SceneTransport> scene = core::MakeScene(scene_name, so);
  auto projector = std::make_shared<VirtualProjector>(scene->width(), scene->height());
  return std::make_unique<VirtualCamera>(scene, projector, VirtualCameraOptions());
}

}  // namespace

double Camera::set_frame_rate(double frames_per_s) {
  throw std::invalid_argument("camera '" + info().id + "' has no frame rate control (asked for " +
                              core::ShortNumber(frames_per_s) + " frames/s)");
}

std::string CameraIdentity(const CameraInfo& camera) {
  std::string id = Joined(Joined(camera.vendor, camera.model), camera.serial);
  if (id.empty() || camera.serial.empty()) id = Joined(id, "(" + camera.id + ")");
  return id;
}

std::vector<CameraInfo> ListCameras() {
  std::vector<CameraInfo> out = ListAravisCameras();
  out.push_back({"virtual", "symphoto",
                 "virtual lab camera (scene '" + std::string(kVirtualScene) + "', " +
                     std::to_string(kVirtualSize) + " x " + std::to_string(kVirtualSize) + ")",
                 "", "virtual"});
  if (OnGuiThread())
    for (const ScreenInfo& s : ListScreens())
      out.push_back({"screen:" + std::to_string(s.index), "symphoto",
                     "screen grab of '" + s.name + "' " + std::to_string(s.width) + " x " +
                         std::to_string(s.height),
                     "", "screen-grab"});
  return out;
}

std::unique_ptr<Camera> OpenCamera(const std::string& id) {
  if (id.empty()) throw std::invalid_argument("OpenCamera: the camera id is empty");
  if (id == "virtual") return OpenVirtual(kVirtualScene);
  if (id.rfind("virtual:", 0) == 0) {
    const std::string scene = id.substr(8);
    for (const core::SceneInfo& s : core::SceneCatalog())
      if (s.name == scene) return OpenVirtual(scene);
    std::string names;
    for (const core::SceneInfo& s : core::SceneCatalog())
      names += (names.empty() ? "" : ", ") + s.name;
    throw DeviceError(
        core::FaultKind::kConfiguration, "camera '" + id + "'",
        "camera '" + id + "' not found: there is no scene '" + scene + "'; scenes: " + names);
  }
  if (id.rfind("screen:", 0) == 0) {
    ScreenGrabOptions o;
    o.screen = id.substr(7);
    return std::make_unique<ScreenGrabCamera>(o);
  }
  const std::vector<CameraInfo> cameras = ListAravisCameras();
  bool listed = false;
  for (const CameraInfo& c : cameras) listed = listed || c.id == id;
  try {
    return std::make_unique<AravisCamera>(id);
  } catch (const DeviceError&) {
    if (listed) throw;  // it is there but failed: that message says why
    std::vector<CameraInfo> all = cameras;
    all.push_back({"virtual", "", "", "", "virtual"});
    throw DeviceError(core::FaultKind::kDisconnected, "camera '" + id + "'",
                      "camera '" + id + "' not found; available: " + Available(all));
  }
}

}  // namespace sp::hw

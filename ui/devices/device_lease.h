#pragma once

#include <functional>

namespace sp::ui {

// Who has the hardware devices: the live preview holds the camera and the projector's screen
// while nothing else needs them, and lets go of both while anything opened through
// rig_measurement.h (an acquisition, a calibration, a validation on the rig, the set-up
// checklist) holds a lease. The first lease makes every holder release at once, before the
// lease's owner opens the devices; the last one returned lets them take the devices back.
//
//   int id = DeviceLease::AddHolder([&] { preview.Release(); }, [&] { preview.Resume(); });
//   { DeviceLease lease;  OpenTheDevices(); ... }          // the preview is released meanwhile
//   DeviceLease::RemoveHolder(id);
//
// GUI thread only (devices are opened and destroyed there).
class DeviceLease {
 public:
  DeviceLease();
  ~DeviceLease();
  DeviceLease(const DeviceLease&) = delete;
  DeviceLease& operator=(const DeviceLease&) = delete;

  // A holder: `release` runs when the first lease is taken and must return once the devices
  // are let go of; `resume` runs when the last lease is returned. Returns the holder's id.
  static int AddHolder(std::function<void()> release, std::function<void()> resume);
  static void RemoveHolder(int id);
  // Leases out now.
  static int held();
};

}  // namespace sp::ui

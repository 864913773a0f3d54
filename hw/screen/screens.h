#pragma once

#include <string>
#include <vector>

class QScreen;

namespace sp::hw {

// A screen as Qt sees it.
struct ScreenInfo {
  int index = 0;             // position in QGuiApplication::screens()
  std::string name;          // the output's name: "HDMI-1", "DP-2" (Xvfb calls each "screen")
  std::string model;         // from the monitor's EDID, or empty
  std::string manufacturer;  // from EDID, or empty
  int x = 0;                 // geometry in device-independent pixels
  int y = 0;
  int width = 0;
  int height = 0;
  double device_pixel_ratio = 1;
  double refresh_hz = 0;
};

// The screens now. GUI thread only; needs a QGuiApplication (else empty).
std::vector<ScreenInfo> ListScreens();

// "0: 'eDP-1' 1920 x 1080 at (0, 0); 1: 'HDMI-1' 1280 x 800 at (1920, 0)", or "none".
std::string DescribeScreens();

// The screen named by `spec`: an index ("1" or "#1") or a name ("HDMI-1"; a model or
// "manufacturer model" also matches). Throws DeviceError("screen 'HDMI-1' not found; screens:
// ...") when nothing matches, and when a name matches more than one screen (then asking for
// an index). GUI thread only.
QScreen* FindScreen(const std::string& spec);

// The index of a screen in QGuiApplication::screens(), or -1.
int ScreenIndex(const QScreen* screen);

}  // namespace sp::hw

#include "hw/screen/screens.h"

#include <QGuiApplication>
#include <QScreen>
#include <cctype>
#include <stdexcept>

#include "hw/device_error.h"

namespace sp::hw {

namespace {

ScreenInfo Describe(QScreen* s, int index) {
  ScreenInfo i;
  i.index = index;
  i.name = s->name().toStdString();
  i.model = s->model().toStdString();
  i.manufacturer = s->manufacturer().toStdString();
  const QRect g = s->geometry();
  i.x = g.x();
  i.y = g.y();
  i.width = g.width();
  i.height = g.height();
  i.device_pixel_ratio = s->devicePixelRatio();
  i.refresh_hz = s->refreshRate();
  return i;
}

bool IsIndex(const std::string& spec, int* index) {
  std::string digits = spec;
  if (!digits.empty() && digits[0] == '#') digits = digits.substr(1);
  if (digits.empty() || digits.size() > 4) return false;
  for (char c : digits)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  *index = std::stoi(digits);
  return true;
}

}  // namespace

std::vector<ScreenInfo> ListScreens() {
  std::vector<ScreenInfo> out;
  if (!qobject_cast<QGuiApplication*>(QCoreApplication::instance())) return out;
  const QList<QScreen*> screens = QGuiApplication::screens();
  for (int i = 0; i < screens.size(); ++i) out.push_back(Describe(screens[i], i));
  return out;
}

std::string DescribeScreens() {
  std::string out;
  for (const ScreenInfo& s : ListScreens()) {
    if (!out.empty()) out += "; ";
    out += std::to_string(s.index) + ": '" + s.name + "'";
    if (!s.model.empty()) out += " (" + s.model + ")";
    out += " " + std::to_string(s.width) + " x " + std::to_string(s.height) + " at (" +
           std::to_string(s.x) + ", " + std::to_string(s.y) + ")";
  }
  return out.empty() ? "none" : out;
}

QScreen* FindScreen(const std::string& spec) {
  if (!qobject_cast<QGuiApplication*>(QCoreApplication::instance()))
    throw std::logic_error("finding screen '" + spec + "' needs a QGuiApplication");
  const QList<QScreen*> screens = QGuiApplication::screens();
  int index = -1;
  if (IsIndex(spec, &index)) {
    if (index >= 0 && index < screens.size()) return screens[index];
    throw DeviceError(core::FaultKind::kDisconnected, "screen '" + spec + "'",
                      "screen '" + spec + "' not found; screens: " + DescribeScreens());
  }
  std::vector<QScreen*> matches;
  for (QScreen* s : screens) {
    const std::string model = s->model().toStdString();
    const std::string full = (s->manufacturer() + " " + s->model()).toStdString();
    if (s->name().toStdString() == spec || (!model.empty() && model == spec) ||
        (!model.empty() && full == spec))
      matches.push_back(s);
  }
  if (matches.size() == 1) return matches[0];
  if (matches.empty())
    throw DeviceError(core::FaultKind::kDisconnected, "screen '" + spec + "'",
                      "screen '" + spec + "' not found; screens: " + DescribeScreens());
  throw DeviceError(core::FaultKind::kConfiguration, "screen '" + spec + "'",
                    "screen name '" + spec + "' matches " + std::to_string(matches.size()) +
                        " screens; give its index instead. Screens: " + DescribeScreens());
}

int ScreenIndex(const QScreen* screen) {
  const QList<QScreen*> screens = QGuiApplication::screens();
  for (int i = 0; i < screens.size(); ++i)
    if (screens[i] == screen) return i;
  return -1;
}

}  // namespace sp::hw

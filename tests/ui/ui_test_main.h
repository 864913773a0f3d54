#pragma once

// The main of the ui layer's widget tests: like SP_TEST_MAIN (fixed seeds, offscreen by
// default) but with a QApplication, which widgets need, and the user's data directory (where the
// acquisitions' sessions go) in the build tree's scratch space. Also small helpers shared by the
// tests.

#include <QApplication>
#include <memory>
#include <string>

#include "core/engine/acquisition.h"
#include "core/lab/scenes.h"
#include "core/lab/virtual_lab.h"
#include "tests/test_main.h"
#include "ui/session/acquisition_source.h"

namespace sp::test {

// A complete acquisition of a small virtual-lab scene (16x16 groove-textured by default).
inline std::shared_ptr<const sp::core::HierarchicalTensor> SmallTensor(
    const std::string& scene = "groove-textured", int width = 16, int height = 16) {
  sp::core::SceneOptions o;
  o.width = width;
  o.height = height;
  sp::core::VirtualLab lab(sp::core::MakeScene(scene, o), sp::core::CameraModelOptions{}, 1);
  return sp::core::Acquire(lab, sp::core::AcquisitionOptions{}).tensor;
}

// The 16x16 textured groove of the virtual lab, as the GUI names a source.
inline sp::ui::SourceSpec Groove16() {
  sp::ui::SourceSpec s;
  s.scene = "groove-textured";
  s.width = 16;
  s.height = 16;
  return s;
}

}  // namespace sp::test

#define SP_UI_TEST_MAIN(TestClass)                                                              \
  int main(int argc, char** argv) {                                                             \
    if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen"); \
    std::srand(sp::test::kSeed);                                                                \
    qputenv("XDG_DATA_HOME", sp::test::ScratchDir("ui_data/" #TestClass).c_str());             \
    QApplication app(argc, argv);                                                               \
    TestClass tc;                                                                               \
    return QTest::qExec(&tc, argc, argv);                                                       \
  }

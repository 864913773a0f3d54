// The layers point down, read from the #include lines of the source tree: no core folder
// includes a folder above it, core includes nothing of hw, ui or app, hw nothing of ui or app,
// ui nothing of app. A folder new to core must be given its place below.

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "tests/test_main.h"

namespace fs = std::filesystem;

namespace {

// core's folders from the bottom up: each may include only itself and those before it.
const std::vector<std::string> kCoreOrder = {
    "base",       // formatting, option checks and threads, shared by every layer
    "tensor",     // images, the ray space, the hierarchical tensor
    "sensor",     // camera response and noise, Bayer mosaic, HDR merge
    "engine",     // the measurement interface, the acquisition engine, error by class of light
    "io",         // files: npy, images, the tensor file, the capture journal
    "baselines",  // brute force and Lanczos
    "eval",       // the methods side by side, self-validation, reports, bench
    "run",        // the run controller
    "lab",        // the virtual lab's scenes and device
    "calib",      // calibration, and the mirror-array rig model over the lab
    "source",     // what to measure (SourceSpec) and the one builder of its measurements
};

// The top-level layers, from the bottom up.
const std::vector<std::string> kLayers = {"core", "hw", "ui", "app"};

int Rank(const std::vector<std::string>& order, const std::string& name) {
  for (size_t i = 0; i < order.size(); ++i)
    if (order[i] == name) return int(i);
  return -1;
}

struct Include {
  std::string file;  // relative to the source tree
  int line = 0;
  std::string target;  // "core/engine/acquisition.h"
};

std::vector<Include> IncludesUnder(const fs::path& root, const std::string& layer) {
  static const std::regex quoted("^\\s*#\\s*include\\s*\"([^\"]+)\"");
  std::vector<Include> out;
  for (const auto& entry : fs::recursive_directory_iterator(root / layer)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".h" && ext != ".cpp")) continue;
    std::ifstream in(entry.path());
    std::string text;
    for (int n = 1; std::getline(in, text); ++n) {
      std::smatch m;
      if (std::regex_search(text, m, quoted))
        out.push_back({fs::relative(entry.path(), root).string(), n, m[1].str()});
    }
  }
  return out;
}

// "core/engine/x.h" -> {"core", "engine"}; an include of a file beside it has no folder.
std::pair<std::string, std::string> LayerAndFolder(const std::string& path) {
  const size_t a = path.find('/');
  if (a == std::string::npos) return {"", ""};
  const size_t b = path.find('/', a + 1);
  return {path.substr(0, a), b == std::string::npos ? "" : path.substr(a + 1, b - a - 1)};
}

}  // namespace

class TestLayers : public QObject {
  Q_OBJECT
 private slots:
  void everyCoreFolderHasItsPlace() {
    const fs::path core = fs::path(sp::test::SourceDir()) / "core";
    QVERIFY(fs::is_directory(core));
    for (const auto& entry : fs::directory_iterator(core))
      if (entry.is_directory())
        QVERIFY2(Rank(kCoreOrder, entry.path().filename().string()) >= 0,
                 qPrintable("core/" + QString::fromStdString(entry.path().filename().string()) +
                            " has no place in the layer order of tests/core/test_layers.cpp"));
  }

  void includesPointDown() {
    const fs::path root = sp::test::SourceDir();
    QStringList problems;
    int64_t checked = 0;
    for (const std::string& layer : kLayers) {
      for (const Include& inc : IncludesUnder(root, layer)) {
        const auto [to_layer, to_folder] = LayerAndFolder(inc.target);
        const int to_rank = Rank(kLayers, to_layer);
        if (to_rank < 0) continue;  // a library's header, or a generated one
        ++checked;
        const auto [from_layer, from_folder] = LayerAndFolder(inc.file);
        const QString where =
            QString::fromStdString(inc.file + ":" + std::to_string(inc.line) + " includes " +
                                   inc.target);
        if (to_rank > Rank(kLayers, from_layer)) {
          problems << where + " (" + QString::fromStdString(from_layer) + " is below " +
                          QString::fromStdString(to_layer) + ")";
        } else if (from_layer == "core" && to_layer == "core" &&
                   Rank(kCoreOrder, to_folder) > Rank(kCoreOrder, from_folder)) {
          problems << where + " (core/" + QString::fromStdString(from_folder) +
                          " is below core/" + QString::fromStdString(to_folder) + ")";
        }
      }
    }
    QVERIFY(checked > 500);  // the tree was read
    QVERIFY2(problems.isEmpty(), qPrintable(problems.join("\n")));
  }
};

SP_TEST_MAIN(TestLayers)
#include "test_layers.moc"

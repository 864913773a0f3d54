#include "ui/acquisition/level_table_model.h"

#include <QLocale>

#include "core/engine/light_classes.h"

#include "ui/common/metatypes.h"

namespace sp::ui {

namespace {

struct ColumnInfo {
  const char* title;
  const char* tip;
};

const ColumnInfo kColumns[LevelTableModel::kColumnCount] = {
    {"Level", "Hierarchy level (0: the floodlit image); Lanczos: iteration"},
    {"Patterns", "HDR images captured at this level (colours of the conflict graph's square)"},
    {"Lit blocks", "Projector blocks lit at this level: the vertices of the conflict graph G"},
    {"G edges", "Edges of G: pairs of blocks whose transport is still unknown"},
    {"G\u00b2 edges", "Edges of G\u00b2: pairs of blocks that may not share a pattern"},
    {"Clique bound",
     "Size of a clique found in G\u00b2: blocks that pairwise may not share a pattern, so no "
     "schedule of this level takes fewer patterns than this"},
    {"Tested", "Unresolved nodes tested at this level"},
    {"Rank-1", "Nodes that became rank-1 leaves"},
    {"Empty", "New nodes found below the noise floor (empty leaves)"},
    {"Pixel", "New single-entry leaves"},
    {"Subdivided", "Tested nodes that failed the rank-1 test and were split"},
    {"Coarse", "Dual photography: nodes kept at their coarse estimate"},
    {"Left", "Nodes left unresolved for the next level"},
    {"Engine", "Engine time of the level: scheduling, subtraction, tests (no capture)"},
    {"Capture", "Capture time of the level's images on the (simulated) rig"},
    {"Relit error (worst class)",
     "The headline relit error after the level: the largest RMS relative error, against ground "
     "truth, over the classes of light (point, line, edge, block mosaics, smooth light; floodlit "
     "light is the acquisition's own first capture and not counted)"},
    {"Point light", "RMS relative error of images relit by one projector ray (a column of T)"},
    {"Line light", "RMS relative error of images relit by one full row or column of rays"},
    {"Broad light",
     "The worst RMS relative error of broad light: random block mosaics (2 to 16 rays) and smooth "
     "light; broad light averages a tensor's errors away"},
    {"Missing light",
     "The share of the floodlit image's light that the tensor's floodlit rendering lacks after the "
     "level (negative: it adds light): what empty leaves cut away, measured against the floodlit "
     "capture, so also on a rig without ground truth"},
    {"Saturated",
     "Pixel values of the level's images that saturated at every exposure: only lower bounds. "
     "Each takes what the parent block's estimate predicts for it and enters no test or leaf"},
    {"Storage", "Leaf storage after the level (float32 factors)"},
};

QString Seconds(double s) {
  if (s < 1e-3) return QString::number(s * 1e6, 'f', 0) + QStringLiteral(" \u00b5s");
  if (s < 1) return QString::number(s * 1e3, 'f', 1) + QStringLiteral(" ms");
  if (s < 120) return QString::number(s, 'f', 2) + QStringLiteral(" s");
  return QString::number(s / 60, 'f', 1) + QStringLiteral(" min");
}

QString Bytes(int64_t b) {
  const double v = double(b);
  if (v < 1024) return QString::number(b) + QStringLiteral(" B");
  if (v < 1024.0 * 1024) return QString::number(v / 1024, 'f', 1) + QStringLiteral(" KB");
  if (v < 1024.0 * 1024 * 1024)
    return QString::number(v / (1024.0 * 1024), 'f', 2) + QStringLiteral(" MB");
  return QString::number(v / (1024.0 * 1024 * 1024), 'f', 2) + QStringLiteral(" GB");
}

}  // namespace

LevelTableModel::LevelTableModel(QObject* parent) : QAbstractTableModel(parent) {
  RegisterMetaTypes();
}

int LevelTableModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(levels_.size());
}

int LevelTableModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : kColumnCount;
}

double LevelTableModel::Raw(const core::LevelStats& s, int column) {
  switch (column) {
    case kLevel:
      return s.level;
    case kPatterns:
      return double(s.patterns);
    case kLitBlocks:
      return double(s.lit_blocks);
    case kConflictEdges:
      return double(s.conflict_edges);
    case kSquareEdges:
      return double(s.square_edges);
    case kCliqueBound:
      return double(s.clique_bound);
    case kTested:
      return double(s.tested);
    case kRank1:
      return double(s.rank1);
    case kEmpty:
      return double(s.empty);
    case kPixel:
      return double(s.pixel);
    case kSubdivided:
      return double(s.subdivided);
    case kCoarse:
      return double(s.coarse);
    case kUnresolved:
      return double(s.unresolved);
    case kEngineSeconds:
      return s.engine_s;
    case kCaptureSeconds:
      return s.capture_s;
    case kRelitError:
      return s.relit_error;
    case kPointError:
      return s.error.valid() ? s.error.of(core::LightClass::kPoint).rms : -1;
    case kLineError:
      return s.error.valid() ? s.error.of(core::LightClass::kLine).rms : -1;
    case kBroadError:
      return s.error.valid() ? s.error.broad : -1;
    case kMissingLight:
      return s.missing_light;
    case kSaturated:
      return double(s.saturated);
    case kStorage:
      return double(s.storage_bytes);
    default:
      return 0;
  }
}

QVariant LevelTableModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.parent().isValid() || index.row() < 0 ||
      index.row() >= rowCount() || index.column() < 0 || index.column() >= kColumnCount)
    return {};
  const core::LevelStats& s = levels_[size_t(index.row())];
  const int c = index.column();
  switch (role) {
    case Qt::DisplayRole: {
      switch (c) {
        case kEngineSeconds:
        case kCaptureSeconds:
          return Seconds(Raw(s, c));
        case kRelitError:
        case kPointError:
        case kLineError:
        case kBroadError: {
          const double e = Raw(s, c);
          return e < 0 ? QStringLiteral("\u2013")
                       : QString::number(100 * e, 'f', 2) + QStringLiteral(" %");
        }
        case kMissingLight:
          return QString::number(100 * s.missing_light, 'f', 3) + QStringLiteral(" %");
        case kStorage:
          return Bytes(s.storage_bytes);
        default:
          return QLocale().toString(static_cast<qlonglong>(Raw(s, c)));
      }
    }
    case Qt::UserRole:
      return Raw(s, c);
    case Qt::TextAlignmentRole:
      return QVariant::fromValue(Qt::Alignment(Qt::AlignRight | Qt::AlignVCenter));
    case Qt::ToolTipRole:
      return tr(kColumns[c].tip);
    default:
      return {};
  }
}

QVariant LevelTableModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (orientation != Qt::Horizontal || section < 0 || section >= kColumnCount) return {};
  if (role == Qt::DisplayRole) return tr(kColumns[section].title);
  if (role == Qt::ToolTipRole) return tr(kColumns[section].tip);
  return {};
}

int64_t LevelTableModel::totalPatterns() const {
  int64_t n = 0;
  for (const auto& s : levels_) n += s.patterns;
  return n;
}

void LevelTableModel::appendLevel(const sp::core::LevelStats& stats) {
  const int row = rowCount();
  beginInsertRows(QModelIndex(), row, row);
  levels_.push_back(stats);
  endInsertRows();
}

void LevelTableModel::clear() {
  if (levels_.empty()) return;
  beginResetModel();
  levels_.clear();
  endResetModel();
}

}  // namespace sp::ui

#pragma once

#include <QAbstractTableModel>
#include <vector>

#include "core/engine/acquisition.h"

namespace sp::ui {

// The per-level statistics of an acquisition as a table: one row per level (hierarchy level,
// Lanczos iteration, or the brute-force sweep), one column per figure of core::LevelStats. Rows
// are appended while the acquisition runs.
//
//   LevelTableModel model;
//   connect(session, &AcquisitionSession::levelFinished, &model, &LevelTableModel::appendLevel);
//   tableView->setModel(&model);
//
// Display text is formatted ("12.3 ms", "1.75 %"; an error without ground truth is "\u2013");
// Qt::UserRole gives the raw number (double; an error without ground truth is -1),
// Qt::ToolTipRole explains the column. The errors are core::ErrorByClass's: the headline, then
// point, line and broad light. GUI thread only.
class LevelTableModel : public QAbstractTableModel {
  Q_OBJECT

 public:
  enum Column {
    kLevel,
    kPatterns,
    kLitBlocks,
    kConflictEdges,
    kSquareEdges,
    kCliqueBound,  // a clique of G^2: no schedule of the level takes fewer patterns
    kTested,
    kRank1,
    kEmpty,
    kPixel,
    kSubdivided,
    kCoarse,
    kUnresolved,
    kEngineSeconds,
    kCaptureSeconds,
    kRelitError,  // the headline: the worst class of light but floodlit
    kPointError,  // point light (one ray lit)
    kLineError,   // line light (one row or column lit)
    kBroadError,  // the worst of the block mosaics and smooth light
    kMissingLight,  // the floodlit light the tensor lacks (LevelStats::missing_light)
    kSaturated,     // values saturated at every exposure (LevelStats::saturated)
    kStorage,
    kColumnCount
  };

  explicit LevelTableModel(QObject* parent = nullptr);

  int rowCount(const QModelIndex& parent = QModelIndex()) const override;
  int columnCount(const QModelIndex& parent = QModelIndex()) const override;
  QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  QVariant headerData(int section, Qt::Orientation orientation,
                      int role = Qt::DisplayRole) const override;

  const std::vector<core::LevelStats>& levels() const { return levels_; }
  // Total patterns over the rows.
  int64_t totalPatterns() const;

 public slots:
  void appendLevel(const sp::core::LevelStats& stats);
  void clear();

 private:
  static double Raw(const core::LevelStats& s, int column);
  std::vector<core::LevelStats> levels_;
};

}  // namespace sp::ui

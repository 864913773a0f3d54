#pragma once

#include <QImage>
#include <QWidget>
#include <memory>

#include "ui/common/job_worker.h"
#include "ui/common/metatypes.h"
#include "ui/hierarchy/hierarchy_analysis.h"

QT_BEGIN_NAMESPACE
class QCheckBox;
class QLabel;
class QSpinBox;
QT_END_NAMESPACE

namespace sp::ui {

class ImageView;
class LevelBars;

// The hierarchy visualizer: per-level stacked bars of rank-1 / empty / pixel / subdivided /
// unresolved nodes (the paper's Fig. 9); for a chosen scanline (picked on the floodlit image),
// the slice of T between its camera and projector rays (Fig. 2 row c) beside the map of the
// level at which each entry's node became a leaf (Fig. 2 row d, block outlines drawn); and,
// for a block clicked in the map, its node's c and r images (the rank-1 factors u over the
// camera block and v over the projector block). Analysis runs on worker threads; the newest
// request wins.
//
//   HierarchyView v;
//   v.setTensor(tensor);
//   v.setScanline(20);
//   v.selectNode(v.slice()->NodeAt(3, 40));
//
// GUI thread only.
class HierarchyView : public QWidget {
  Q_OBJECT

 public:
  explicit HierarchyView(QWidget* parent = nullptr);
  ~HierarchyView() override;

  void setTensor(std::shared_ptr<const core::HierarchicalTensor> tensor);
  std::shared_ptr<const core::HierarchicalTensor> tensor() const { return tensor_; }
  void setScanline(int y);
  int scanline() const { return scanline_; }
  void selectNode(int32_t node);
  int32_t selectedNode() const { return selected_; }
  // The shown slice (null until the first is computed) and whether it is the current line's.
  const ScanlineSlice* slice() const { return slice_.get(); }
  bool sliceUpToDate() const;
  bool countsUpToDate() const { return counts_ready_; }
  LevelBars* levelBars() const { return bars_; }
  ImageView* levelMap() const { return level_map_; }
  ImageView* factorU() const { return u_view_; }
  ImageView* factorV() const { return v_view_; }

 signals:
  void countsShown();
  void sliceShown(int y);
  void nodeSelected(int node);

 private:
  struct TensorSummary;
  void buildUi();
  void showSummary(std::shared_ptr<const TensorSummary> s);
  void showSlice(std::shared_ptr<const ScanlineSlice> s);
  void requestSlice();
  void drawMapOverlay(QPainter& p, bool level_map) const;
  void drawPickerOverlay(QPainter& p) const;
  void updateLegend();

  std::shared_ptr<const core::HierarchicalTensor> tensor_;
  std::shared_ptr<const ScanlineSlice> slice_;
  int scanline_ = 0;
  int32_t selected_ = -1;
  int max_level_ = 0;
  bool counts_ready_ = false;

  LevelBars* bars_ = nullptr;
  QCheckBox* percent_check_ = nullptr;
  ImageView* picker_ = nullptr;
  QSpinBox* line_spin_ = nullptr;
  ImageView* value_map_ = nullptr;
  ImageView* level_map_ = nullptr;
  QLabel* legend_ = nullptr;
  QLabel* info_ = nullptr;
  ImageView* u_view_ = nullptr;
  ImageView* v_view_ = nullptr;

  JobWorker summary_worker_;  // destroyed (joined) before the widgets above go
  JobWorker slice_worker_;
};

}  // namespace sp::ui

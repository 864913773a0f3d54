#pragma once

#include <QColor>
#include <QWidget>

#include "ui/image/tone_map.h"
#include "ui/relight/light_pattern.h"
#include "ui/session/acquisition_source.h"

QT_BEGIN_NAMESPACE
class QCheckBox;
class QComboBox;
class QLabel;
class QSlider;
class QToolButton;
QT_END_NAMESPACE

namespace sp::ui {

// The relighting view's brush bar, above the two images: the brush (size, hardness, intensity,
// colour, eraser), the projector tile painting is confined to, and undo, redo, clear and "Load
// image…". Groups of a label and its control wrap onto more rows in a narrow window. The bar
// only shows and reports: the view owns the pattern, its history and the file dialog.
//
//   BrushBar bar;
//   connect(&bar, &BrushBar::brushChanged, [&] { pattern.SetBrush(bar.brush()); });
//
// GUI thread only.
class BrushBar : public QWidget {
  Q_OBJECT

 public:
  explicit BrushBar(QWidget* parent = nullptr);

  // The brush the controls show (opacity 1).
  Brush brush() const;
  // Shows `brush` (one that passes Brush::Check) without brushChanged.
  void setBrush(const Brush& brush);
  // The largest radius offered, ray pixels (a smaller radius shown is clamped: brushChanged).
  void setMaxRadius(int px);
  // The radius `px` pixels larger (negative: smaller), as [ and ] do.
  void stepRadius(int px);
  // The eraser on or off, as E does.
  void toggleEraser();
  // The paint tiles of `layout` to choose from (all, or one of its tiles), `tile` current (-1:
  // all); the choice is enabled for a tiled layout only.
  void setTiles(const ViewLayout& layout, int tile);
  void setHistory(bool can_undo, bool can_redo);
  // The brush's own controls enabled (when there is a tensor to paint for).
  void setBrushEnabled(bool enabled);

 signals:
  // The user changed the brush (a slider, the colour, the eraser).
  void brushChanged();
  void paintTileChosen(int tile);
  void undoClicked();
  void redoClicked();
  void clearClicked();
  void loadClicked();

 private:
  void updateLabels();

  QSlider* size_slider_ = nullptr;
  QSlider* hardness_slider_ = nullptr;
  QSlider* intensity_slider_ = nullptr;
  QLabel* size_label_ = nullptr;
  QLabel* intensity_label_ = nullptr;
  QToolButton* colour_button_ = nullptr;
  QToolButton* eraser_button_ = nullptr;
  QComboBox* paint_tile_combo_ = nullptr;
  QToolButton* undo_button_ = nullptr;
  QToolButton* redo_button_ = nullptr;
  QColor colour_ = Qt::white;
};

// The relighting view's display bar, below the two images: which view the relit image shows,
// its exposure and tone curve, the dual image, the EXR and PNG export, and the status line (the
// last update's time, or what an action did). Wrapped as the brush bar. The bar only shows and
// reports: the view renders and writes.
//
//   DisplayBar bar;
//   connect(&bar, &DisplayBar::exposureChanged, [&](double stops) { ... });
//   bar.setStatus(tr("Wrote %1").arg(path));
//
// GUI thread only.
class DisplayBar : public QWidget {
  Q_OBJECT

 public:
  explicit DisplayBar(QWidget* parent = nullptr);

  // The views of `layout` to choose from (all, or one camera tile), `tile` current (-1: all);
  // the choice is enabled for a tiled layout only.
  void setViews(const ViewLayout& layout, int tile);
  // Show these settings without the signals.
  void setExposure(double stops);
  void setToneCurve(ToneCurve curve);
  void setDual(bool dual);
  void setStatus(const QString& text);
  // The exposure, tone and dual controls enabled (when there is a tensor to relight).
  void setRenderEnabled(bool enabled);

 signals:
  void viewChosen(int tile);
  void exposureChanged(double stops);
  void toneCurveChosen(ToneCurve curve);
  void dualToggled(bool dual);
  void exportExrClicked();
  void exportPngClicked();

 private:
  QComboBox* view_combo_ = nullptr;
  QSlider* exposure_slider_ = nullptr;
  QLabel* exposure_label_ = nullptr;
  QComboBox* curve_combo_ = nullptr;
  QCheckBox* dual_check_ = nullptr;
  QLabel* status_ = nullptr;
};

}  // namespace sp::ui

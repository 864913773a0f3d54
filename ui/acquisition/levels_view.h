#pragma once

#include <QWidget>

QT_BEGIN_NAMESPACE
class QTableView;
QT_END_NAMESPACE

namespace sp::ui {

class ErrorChart;
class LevelTableModel;

// The per-level table of an acquisition beside its error-against-time chart; both fill in
// live. Owned and driven by AcquisitionPanel, placed by the main window (a dock of its own).
// GUI thread only.
class LevelsView : public QWidget {
  Q_OBJECT

 public:
  explicit LevelsView(QWidget* parent = nullptr);

  LevelTableModel* model() const { return model_; }
  QTableView* table() const { return table_; }
  ErrorChart* chart() const { return chart_; }

 private:
  LevelTableModel* model_ = nullptr;
  QTableView* table_ = nullptr;
  ErrorChart* chart_ = nullptr;
};

}  // namespace sp::ui

#include "ui/acquisition/levels_view.h"

#include <QHBoxLayout>
#include <QHeaderView>
#include <QSplitter>
#include <QTableView>

#include "ui/acquisition/error_chart.h"
#include "ui/acquisition/level_table_model.h"

namespace sp::ui {

LevelsView::LevelsView(QWidget* parent) : QWidget(parent) {
  auto* root = new QHBoxLayout(this);
  root->setContentsMargins(4, 4, 4, 4);
  auto* split = new QSplitter(Qt::Horizontal, this);
  model_ = new LevelTableModel(this);
  table_ = new QTableView(split);
  table_->setModel(model_);
  table_->setAlternatingRowColors(true);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->verticalHeader()->setVisible(false);
  table_->verticalHeader()->setDefaultSectionSize(table_->fontMetrics().height() + 6);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Interactive);
  table_->horizontalHeader()->setStretchLastSection(false);
  table_->resizeColumnsToContents();
  table_->setWordWrap(false);
  chart_ = new ErrorChart(split);
  split->addWidget(table_);
  split->addWidget(chart_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 1);
  // The table scrolls sideways; the chart needs the width for its legend (a curve per class).
  split->setSizes({1000, 800});
  root->addWidget(split);
  // Keep the newest level in sight while the table fills.
  connect(model_, &QAbstractItemModel::rowsInserted, table_, [this] {
    table_->resizeColumnsToContents();
    table_->scrollToBottom();
  });
}

}  // namespace sp::ui

#pragma once

// Whether two tensor files hold the same tensor, node by node and factor by factor (bit for
// bit): what a resumed or recaptured session must give against an uninterrupted run.
//
//   QVERIFY(sp::test::SameTensor(reference, resumed));

#include <QString>

#include "core/io/tensor_file.h"

namespace sp::test {

inline bool SameTensor(const QString& a_path, const QString& b_path) {
  const core::HierarchicalTensor a = core::ReadTensorFile(a_path.toStdString());
  const core::HierarchicalTensor b = core::ReadTensorFile(b_path.toStdString());
  if (a.nodes().size() != b.nodes().size()) return false;
  for (size_t i = 0; i < a.nodes().size(); ++i)
    if (a.nodes()[i].kind != b.nodes()[i].kind || a.nodes()[i].a != b.nodes()[i].a ||
        a.nodes()[i].b != b.nodes()[i].b)
      return false;
  return a.factors() == b.factors();
}

}  // namespace sp::test

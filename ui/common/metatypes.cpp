#include "ui/common/metatypes.h"

namespace sp::ui {

void RegisterMetaTypes() {
  qRegisterMetaType<sp::core::LevelStats>();
  qRegisterMetaType<sp::ui::RunProgress>();
  qRegisterMetaType<std::shared_ptr<const sp::ui::CaptureFrame>>();
  qRegisterMetaType<std::shared_ptr<const sp::ui::RunOutcome>>();
  qRegisterMetaType<std::shared_ptr<const sp::ui::AcquisitionSource>>();
  qRegisterMetaType<std::shared_ptr<const sp::core::HierarchicalTensor>>();
  qRegisterMetaType<std::shared_ptr<const sp::core::Image>>();
}

}  // namespace sp::ui

#include "ui/common/metatypes.h"

namespace sp::ui {

void RegisterMetaTypes() {
  qRegisterMetaType<sp::core::LevelStats>();
  qRegisterMetaType<sp::core::RunProgress>();
  qRegisterMetaType<std::shared_ptr<const sp::core::CaptureFrame>>();
  qRegisterMetaType<std::shared_ptr<const sp::core::RunOutcome>>();
  qRegisterMetaType<std::shared_ptr<const sp::ui::AcquisitionSource>>();
  qRegisterMetaType<std::shared_ptr<const sp::core::HierarchicalTensor>>();
  qRegisterMetaType<std::shared_ptr<const sp::core::Image>>();
}

}  // namespace sp::ui

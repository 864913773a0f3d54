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
  qRegisterMetaType<sp::core::FaultEvent>();
  qRegisterMetaType<sp::core::StorageStatus>();
}

}  // namespace sp::ui

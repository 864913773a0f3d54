#include "ui/calibration/device_setup_dialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLabel>
#include <QSpinBox>

#include "ui/calibration/calibration_wizard.h"

namespace sp::ui {

bool AskDeviceCalibrationSetup(QWidget* parent, const DeviceChoice& choice,
                               core::CalibrationOptions* options, bool* prompt_projector_off) {
  QDialog setup(parent);
  setup.setWindowTitle(CalibrationWizard::tr("Calibrate the rig"));
  auto* form = new QFormLayout(&setup);
  form->addRow(new QLabel(CalibrationWizard::tr("Camera <b>%1</b>, projector <b>%2</b>")
                              .arg(choice.camera.toHtmlEscaped(), choice.screen.toHtmlEscaped())));
  auto* views = new QComboBox;
  views->addItem(CalibrationWizard::tr("3 \u00d7 3 mirror array"), 3);
  views->addItem(CalibrationWizard::tr("1 \u00d7 1 (coaxial rig, no mirrors)"), 1);
  form->addRow(CalibrationWizard::tr("Views"), views);
  auto* width = new QSpinBox;
  auto* height = new QSpinBox;
  for (QSpinBox* b : {width, height}) {
    b->setRange(3, 8192);
    b->setValue(48);
    b->setSuffix(CalibrationWizard::tr(" rays"));
  }
  form->addRow(CalibrationWizard::tr("Ray space width"), width);
  form->addRow(CalibrationWizard::tr("Ray space height"), height);
  auto* prompt = new QCheckBox(
      CalibrationWizard::tr("Ask me to switch the projector off for the dark image"));
  prompt->setToolTip(CalibrationWizard::tr(
      "Without it the projector's black level is not measured: its black counts as dark"));
  form->addRow(prompt);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
  QObject::connect(buttons, &QDialogButtonBox::accepted, &setup, &QDialog::accept);
  QObject::connect(buttons, &QDialogButtonBox::rejected, &setup, &QDialog::reject);
  form->addRow(buttons);
  if (setup.exec() != QDialog::Accepted) return false;
  options->views_x = options->views_y = views->currentData().toInt();
  options->ray_width = width->value();
  options->ray_height = height->value();
  *prompt_projector_off = prompt->isChecked();
  return true;
}

}  // namespace sp::ui

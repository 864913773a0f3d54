#pragma once

#include <QtGlobal>

#include "core/calib/calibration.h"

QT_BEGIN_NAMESPACE
class QChart;
QT_END_NAMESPACE

namespace sp::ui {

// The photon transfer curve of the calibration wizard's noise step, as a new chart (the
// caller owns it): the temporal variance above the dark frames' against the signal above dark,
// on log axes, the points the gain was fitted to apart from the others, and the line of the
// fitted gain K. Points not above zero on both axes are left out (a log axis holds none). Null
// `profile` (the step has not run): the empty chart with its title.
//
//   view->setChart(PhotonTransferChart(noise ? &noise->profile : nullptr));
QChart* PhotonTransferChart(const core::CameraNoiseProfile* profile);

}  // namespace sp::ui

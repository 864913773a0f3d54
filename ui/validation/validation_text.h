#pragma once

#include <QString>

#include "core/engine/light_classes.h"
#include "core/run/run_controller.h"

namespace sp::ui {

// A relative error as the views show it: "1.75 %", or "\u2013" when negative (no figure).
QString PercentText(double relative);

// A class of light as the views name it: "point", "line", "edge", "4\u00d74 blocks", "smooth".
QString LightClassLabel(core::LightClass c);

// The self-validation of a run in one line, as the acquisition panel shows it: "Validation:
// estimated error 2.31 % [1.80 %, 2.90 %], noise floor 0.40 %, 32 captures (64.0 s), true
// 2.10 %" (true only where there is ground truth); or why there is none (cancelled, failed, no
// capture saw light). Empty when the run asked for no validation or could have none (brute
// force, a cancelled or failed acquisition).
QString ValidationSummary(const core::RunOutcome& outcome);

}  // namespace sp::ui

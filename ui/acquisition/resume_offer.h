#pragma once

#include <QString>

QT_BEGIN_NAMESPACE
class QWidget;
QT_END_NAMESPACE

namespace sp::ui {

class AcquisitionPanel;
class DevicesPanel;

// Offers to resume an acquisition that did not finish (FindInterruptedRuns under the panel's
// sessions root): a question box (object name "resumeDialog") names the run, when it started,
// its session and the frames it keeps, with "Resume" ("resumeButton": the devices panel and the
// acquisition panel take the run's devices and settings, and the run continues from its frames),
// "Discard its captures" ("discardButton": the session is removed) and "Not now". With several,
// the newest is offered at start (`asked` false); when the user asks (`asked` true) they choose
// from a list, and are told when there is none. Returns a line for the status bar. GUI thread.
QString OfferInterruptedRuns(QWidget* parent, AcquisitionPanel* acquisition, DevicesPanel* devices,
                             bool asked);

}  // namespace sp::ui

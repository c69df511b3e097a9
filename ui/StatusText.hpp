#pragma once
// What the studio says about its products, as plain text (no widgets), so that the viewport's
// overlay, the panels and the tests word a state the same way.
#include "core/relief/Method.hpp"

#include <QString>

namespace relievo::ui {

class Scheduler;

// Why the view shows `shown` where the project asks for `asked`, as a phrase for the overlay
// (without parentheses):
//   "interval until the cone map is ready"       the map is on its way (or waits for the model)
//   "cone map cancelled — interval shown"        the user stopped its job (Compute starts it again)
//   "cone map failed: WHY — interval shown"      its job failed
// Empty when nothing is substituted (shown == asked) or `asked` steps by no cone map.
QString coneStatusText(const Scheduler& scheduler, Method shown, Method asked);

// Why light-set frames march their shadows where the project asks for horizon-map shadows
// (ALGORITHMS.md §11), as a phrase for the overlay:
//   "ray-marched shadows until the horizon map is ready"     computing (or waiting for the model)
//   "horizon map cancelled — ray-marched shadows"            the user stopped its job
//   "horizon map failed: WHY — ray-marched shadows"          its job failed
// Empty when the project asks for no horizon map or it is shown (`shown`).
QString horizonStatusText(const Scheduler& scheduler, bool shown);

// A core error message worded for the studio: a hint that names a command-line option
// ("choose one channel with --channel") names the panel control that does the same instead.
QString studioErrorText(const QString& coreMessage);

}  // namespace relievo::ui

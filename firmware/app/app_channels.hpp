// The task channels (firmware/channels/task_channels.hpp) under the application's names, as
// the control and perception tasks and parallax-fw use them.
#pragma once

#include "firmware/channels/task_channels.hpp"

namespace parallax::app {

using channels::CameraHealth;
using channels::Decision;
using channels::DetectionSummary;
using channels::kDecisionDetections;
using channels::OperatorCommand;
using channels::PoseSample;

}  // namespace parallax::app

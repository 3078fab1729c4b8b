#pragma once
// A long recording in windows of consecutive shots, each an EvaluationInput of its own (its camera
// frames, the LiDAR frames nearest them, their poses and ground truth), so that a map coloured
// from one window holds only that window's scans: the evaluation's maps and the run's output map
// of a drive of any length (evaluation.window_shots).

#include <functional>

#include "evaluation/evaluator.h"

namespace lvba {

// True when `input` has more evaluated shots than `window_shots` (> 0).
bool NeedsShotWindows(const EvaluationInput& input, int window_shots);

// Calls `visit` for each window of `window_shots` evaluated shots, in order; a last window shorter
// than half of it joins the one before (held-out colouring needs two shots in each). Every camera
// frame is in one window (frames before the first evaluated shot in the first); a window without
// a LiDAR frame is skipped. The window's input points into a dataset that lives for the call.
void ForEachShotWindow(const EvaluationInput& input, int window_shots,
                       const std::function<void(const EvaluationInput& window)>& visit);

}  // namespace lvba

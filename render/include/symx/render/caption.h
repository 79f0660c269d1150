// What one panel of a rendered episode shows at frame t: the arm and goal,
// the trail of the end effector up to t, the ghost (if asked for and the
// winner is a transformed view), and the caption: policy, step, distance,
// the view that acted and the value gap.
#pragma once

#include <string>

#include "symx/render/episode.h"
#include "symx/render/offscreen.h"

namespace symx {

// mjr_overlay's two columns for frame t of `episode`
void CaptionOf(const RecordedEpisode& episode, int t, std::string* titles, std::string* values);

PanelContent PanelOf(const RecordedEpisode& episode, int t, bool ghost);

}  // namespace symx

#include "symx/render/caption.h"

#include <cstdio>

namespace symx {

void CaptionOf(const RecordedEpisode& episode, int t, std::string* titles, std::string* values) {
  const EpisodeFrame& f = episode.frames[t];
  const int steps = static_cast<int>(episode.frames.size()) - 1;
  char buf[256];
  if (f.acted) {
    std::snprintf(buf, sizeof(buf), "%s\n%d / %d\n%.1f mm\n%s\n%+.4f", episode.policy.c_str(), f.step, steps,
                  1000.0 * f.distance, f.view.c_str(), static_cast<double>(f.value_gap));
  } else {
    std::snprintf(buf, sizeof(buf), "%s\n%d / %d\n%.1f mm\n-\n-", episode.policy.c_str(), f.step, steps,
                  1000.0 * f.distance);
  }
  *titles = "policy\nstep\ndistance\nview\nV gap";
  *values = buf;
}

PanelContent PanelOf(const RecordedEpisode& episode, int t, bool ghost) {
  PanelContent panel;
  const EpisodeFrame& f = episode.frames[t];
  panel.arm = f.arm;
  for (int i = 0; i <= t; ++i) panel.trail.push_back(episode.frames[i].ee);
  panel.has_ghost = ghost && f.has_ghost;
  panel.ghost = f.ghost;
  CaptionOf(episode, t, &panel.caption_titles, &panel.caption_values);
  return panel;
}

}  // namespace symx

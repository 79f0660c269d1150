#include "symx/render/caption.h"

#include <cstdio>

namespace symx {

void CaptionOf(const RecordedEpisode& episode, int t, std::string* titles, std::string* values) {
  const EpisodeFrame& f = episode.frames[t];
  const int steps = static_cast<int>(episode.frames.size()) - 1;
  char step[64], distance[64], view[160];
  std::snprintf(step, sizeof(step), "%d / %d", f.step, steps);
  std::snprintf(distance, sizeof(distance), "%.1f mm", 1000.0 * f.distance);
  if (f.acted) {
    std::snprintf(view, sizeof(view), "%s\n%+.4f", f.view.c_str(), static_cast<double>(f.value_gap));
  } else {
    std::snprintf(view, sizeof(view), "-\n-");
  }
  // a task without a goal (the pendulum) has no distance line
  *titles = f.has_goal ? "policy\nstep\ndistance\nview\nV gap" : "policy\nstep\nview\nV gap";
  *values = episode.policy + "\n" + step + "\n" + (f.has_goal ? std::string(distance) + "\n" : "") + view;
}

PanelContent PanelOf(const RecordedEpisode& episode, int t, bool ghost) {
  PanelContent panel;
  const EpisodeFrame& f = episode.frames[t];
  panel.state = f.state;
  for (int i = 0; i <= t; ++i) panel.trail.push_back(episode.frames[i].ee);
  panel.has_ghost = ghost && f.has_ghost;
  panel.ghost = f.ghost;
  CaptionOf(episode, t, &panel.caption_titles, &panel.caption_values);
  return panel;
}

}  // namespace symx

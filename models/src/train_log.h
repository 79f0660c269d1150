// The training log of one model (a2c_seedNNN.csv) and the windowed
// statistics of its training episodes that the sidecar also reports.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "symx/models/a2c.h"

namespace symx {

constexpr size_t kLogWindow = 100;   // episodes averaged per log row
constexpr size_t kLogEvery = 1000;   // episodes between log rows

// Success fraction and mean raw return of episodes [end - window, end).
double WindowSuccess(const std::vector<EpisodeRecord>& eps, size_t end, size_t window);
double WindowReturn(const std::vector<EpisodeRecord>& eps, size_t end, size_t window);

// A row every kLogEvery episodes (and one for the last, partial block).
std::string TrainingLogCsv(const std::vector<EpisodeRecord>& eps, int steps_per_episode);

}  // namespace symx

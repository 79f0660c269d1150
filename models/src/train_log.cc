#include "train_log.h"

#include <fmt/format.h>

namespace symx {

double WindowSuccess(const std::vector<EpisodeRecord>& eps, size_t end, size_t window) {
  const size_t begin = end > window ? end - window : 0;
  if (end == begin) return 0.0;
  size_t hits = 0;
  for (size_t i = begin; i < end; ++i) hits += eps[i].success ? 1 : 0;
  return static_cast<double>(hits) / static_cast<double>(end - begin);
}

double WindowReturn(const std::vector<EpisodeRecord>& eps, size_t end, size_t window) {
  const size_t begin = end > window ? end - window : 0;
  if (end == begin) return 0.0;
  double total = 0.0;
  for (size_t i = begin; i < end; ++i) total += eps[i].raw_return;
  return total / static_cast<double>(end - begin);
}

std::string TrainingLogCsv(const std::vector<EpisodeRecord>& eps, int steps_per_episode) {
  std::string csv = "episodes,steps,mean_return_last100,success_50mm_last100\n";
  for (size_t end = kLogEvery; end <= eps.size(); end += kLogEvery) {
    csv += fmt::format("{},{},{:.4f},{:.3f}\n", end, end * steps_per_episode,
                       WindowReturn(eps, end, kLogWindow), WindowSuccess(eps, end, kLogWindow));
  }
  if (eps.size() % kLogEvery != 0) {
    const size_t end = eps.size();
    csv += fmt::format("{},{},{:.4f},{:.3f}\n", end, end * steps_per_episode,
                       WindowReturn(eps, end, kLogWindow), WindowSuccess(eps, end, kLogWindow));
  }
  return csv;
}

}  // namespace symx

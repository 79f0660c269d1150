// Per-episode random streams: episode k of seed s draws from a generator that
// depends on (s, k) only, so results do not depend on batch size or order.
// Evaluation (symx run) and training (symx train) have separate streams.
#pragma once

#include <cstdint>

namespace symx {

// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast, and good enough to draw a
// handful of uniforms per episode.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // uniform in [0, 1) with 53 random bits
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double low, double high) { return low + (high - low) * Uniform(); }

 private:
  uint64_t state_;
};

// The stream of episode `episode` of run seed `seed` (evaluation: symx run).
// Outside implementations reproduce it episode for episode: keep it as it is.
inline SplitMix64 EpisodeStream(uint64_t seed, uint64_t episode) {
  SplitMix64 mix(seed ^ 0x5851F42D4C957F2DULL);
  return SplitMix64(mix.Next() ^ (episode * 0xD1342543DE82EF95ULL + 0x2545F4914F6CDD1DULL));
}

// Domain tag of the training streams ("symxtrai" in ASCII).
inline constexpr uint64_t kTrainingStreamTag = 0x73796D7874726169ULL;

// The stream of training episode `episode` of model seed `seed` (symx train):
// the evaluation stream of a seed hashed from (tag, seed). No small run seed
// gives these episodes, so a model is never evaluated on its own training
// episodes by accident (before trainer 2.0.0, training seed s trained on
// exactly the episodes of run seed s).
inline SplitMix64 TrainingEpisodeStream(uint64_t seed, uint64_t episode) {
  SplitMix64 domain(seed ^ kTrainingStreamTag);
  domain.Next();
  return EpisodeStream(domain.Next(), episode);
}

}  // namespace symx

// Version of the A2C trainer, written into every model's JSON sidecar. Bump it
// when a change alters what a seed trains into.
#pragma once

namespace symx {
inline constexpr const char* kTrainerVersion = "2.0.0";  // 2.0.0: own training streams
}  // namespace symx

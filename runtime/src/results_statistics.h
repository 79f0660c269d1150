// The statistics part of a run's summary (docs/statistics.md): computed once
// after the last episode, written into summary.json and the console table.
#pragma once

#include <string>

#include "symx/runtime/results.h"

namespace symx {

// Fills every group's estimates and profile, and the comparisons with the baseline.
void AddStatistics(RunSummary* summary);

// summary.json: the group's fields (each line "      \"key\": value,\n")
std::string GroupStatisticsJson(const GroupSummary& g);
// summary.json: the top-level "statistics" and "comparisons" fields, each line ending ",\n"
std::string RunStatisticsJson(const RunSummary& s);

// "IQM [lo, hi]" in a fixed width, for the console table
std::string IntervalCell(double value, const stats::Interval& ci);
// the console block of comparisons against the baseline ("" if there are none)
std::string ComparisonTable(const RunSummary& s);

}  // namespace symx

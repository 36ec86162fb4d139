#pragma once
// Reading the CSV logs (progress.csv, monitor.csv) the trainer writes, with the library's own splitter.

#include "vild/core/csv.h"

namespace vild::testing_util {

using vild::SplitCsvLine;

}  // namespace vild::testing_util

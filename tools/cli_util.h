#pragma once
// Helpers shared by the CLI's training commands.

#include <functional>
#include <string>
#include <vector>

#include "vild/rl/trainer.h"

namespace vild::cli {

std::string FormatDuration(double seconds);  // h:mm:ss
double Median(std::vector<double> v);
// A progress bar on a terminal; plain lines (one per logged row) otherwise.
std::function<void(const rl::ProgressInfo&)> MakeReporter();
// Writes `text` to `path` through a temporary file and a rename.
void WriteTextAtomically(const std::string& path, const std::string& text);

}  // namespace vild::cli

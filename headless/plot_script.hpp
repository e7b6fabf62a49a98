// Embedded matplotlib scripts (suite report, evaluate --diagnose): run as
// `python3 -c SCRIPT ARGS...` with $PYTHON overriding the interpreter; exit 4 = no matplotlib.
#pragma once
#include <string>
#include <vector>

namespace arvo::cli {

/// Runs `script` with `args`; returns "" on success or why there are no plots.
std::string runPlotScript(const char* script, const std::vector<std::string>& args);

}  // namespace arvo::cli

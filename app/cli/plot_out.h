#pragma once
/// `--plot FILE.svg|png` of bench, sweep and bench --scaling. The figures
/// are drawn by the Python helpers (python/specula/plot.py, matplotlib), the
/// same functions a notebook calls, so the CLI's plot and the notebook's
/// are one implementation; the price is python3 with matplotlib at run time,
/// which checkPlotOutput asks for before any measuring.
#include <string>

namespace specula::cli {

/// Throws specula::Error unless `path` ends in .svg or .png, its folder
/// exists, and the interpreter can import matplotlib.
void checkPlotOutput(const std::string& path);

/// Draws `kind` ("bench", "sweep", "scaling") of `report` (the JSON, or
/// the CSV for scaling, as --out writes it) into `path`, atomically.
void writePlot(const std::string& kind, const std::string& report, const std::string& path);

}  // namespace specula::cli

#pragma once
/// Number and field formatting shared by every report writer (bench, culling,
/// scaling, sweep, POV-Ray export) and the workbench's exports, so a figure
/// reads the same in every table.
#include <string>

namespace specula::text {

/// `v` through one printf conversion (`format` holds exactly one, for a double).
std::string fmt(const char* format, double v);
/// Seconds with the precision their size deserves: 123.4, 12.34, 1.234,
/// 0.1234, then 1.23e-04 below a millisecond.
std::string fmtSeconds(double v);
/// A speed-up factor: 123×, 12.3×, 1.23×; "—" where there is none.
std::string fmtFactor(double v);
/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a newline.
std::string csvField(const std::string& s);

}  // namespace specula::text

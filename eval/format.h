#pragma once
/// Number and field formatting shared by every report writer (bench, culling,
/// scaling, sweep, POV-Ray export) and the workbench's exports, so a figure
/// reads the same in every table.
#include <initializer_list>
#include <string>

namespace specula::text {

/// `v` through one printf conversion (`format` holds exactly one, for a double).
std::string fmt(const char* format, double v);
/// Seconds with the precision their size deserves: 123.4, 12.34, 1.234,
/// 0.1234, then 1.23e-04 below a millisecond.
std::string fmtSeconds(double v);
/// A speed-up factor: 123×, 12.3×, 1.23×; "—" where there is none.
std::string fmtFactor(double v);
/// Each of `values` through `format` (one conversion, for a double), joined
/// by commas: "1,2.5,3" (a point on a command line, a POV-Ray vector's inside).
std::string fmtList(const char* format, std::initializer_list<double> values);
/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a newline.
std::string csvField(const std::string& s);
/// The header cells of the per-stage columns of every bench CSV, each
/// starting with a comma: ",prepare_median,prepare_min,prepare_max, ...
/// ,total_max,render_cpu_median,render_cpu_min,render_cpu_max".
std::string csvStageColumns();
/// One statistic's cells under those columns: ",median,min,max" through `format`.
std::string csvStatCells(const char* format, double median, double min, double max);

}  // namespace specula::text

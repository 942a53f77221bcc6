// `specula merge PART.json... --out TABLE.md|.csv|.json`: the part files of a
// sharded sweep or bench (`sweep ... --shard I/N --out PART.json`) joined into the
// sweep's one table (eval/sweep_rows.h).
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "eval/bench.h"
#include "eval/bench_rows.h"
#include "eval/sweep_rows.h"

namespace specula::cli {

int mergeCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("merge");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;
    const std::string* out = a.get("--out");
    if (!out) throw Error("merge: --out TABLE.md|.csv|.json is required");
    auto dot = out->rfind('.');
    const std::string fmt = dot == std::string::npos ? "" : out->substr(dot + 1);
    if (fmt != "md" && fmt != "csv" && fmt != "json") throw Error(*out + ": --out must end in .md, .csv or .json");
    if (a.positional.empty()) throw Error("merge: give the part files (PART.json...)");
    checkTextOutputPath(*out);
    std::vector<nlohmann::json> parts;
    for (const std::string& path : a.positional) {
        std::ifstream in(path);
        if (!in) throw Error(path + ": cannot be read");
        std::stringstream ss;
        ss << in.rdbuf();
        try {
            parts.push_back(nlohmann::json::parse(ss.str()));
        } catch (const nlohmann::json::exception& e) {
            throw Error(path + ": not JSON (" + std::string(e.what()) + ")");
        }
    }
    if (parts.front().is_object() && parts.front().value("specula_part", "") == "bench") {
        std::vector<RowOrigin> origins;
        BenchReport rep = mergeBenchParts(parts, a.positional, origins);
        writeSpreadBenchReport(rep, origins, *out);
        std::cout << benchMarkdown(rep) << "\nwrote " << *out << "\n";
        return 0;
    }
    ErrorMetric metric{};
    const std::string* metricText = a.get("--metric");
    if (metricText) metric = parseErrorMetric(*metricText, "--metric");
    SweepResult r = mergeSweepParts(parts, a.positional, metricText ? &metric : nullptr);
    std::string text = fmt == "json" ? sweepJson(r).dump(2) + "\n" : fmt == "csv" ? sweepCsv(r) : sweepMarkdown(r);
    writeTextFileAtomic(*out, text);
    std::cout << sweepMarkdown(r) << "\nwrote " << *out << "\n";
    return 0;
}

}  // namespace specula::cli

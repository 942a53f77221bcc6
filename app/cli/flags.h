#pragma once
/// Every verb's flags in one table. The parser (app/cli/args.h) accepts
/// exactly the flags listed here and `specula VERB --help` prints this same
/// table, so the usage text cannot drift from what is accepted. Plain data
/// and strings only: the tests compile this file on its own to read the
/// table they check the binary's --help against.
#include <string>
#include <vector>

namespace specula::cli {

enum class FlagKind {
    Switch,    // --flag
    Value,     // --flag VALUE or --flag=VALUE; the last one given wins
    Repeated,  // like Value, but every occurrence is kept (sweep's --vary)
};

struct FlagSpec {
    std::string name;  // "--width"
    FlagKind kind;
    std::string value;  // what the value looks like ("W", "FILE.json"); empty for a switch
    std::string help;   // one line
};

struct VerbSpec {
    std::string name;                // "render"
    std::vector<std::string> usage;  // synopsis lines, each after "specula "
    std::string summary;             // one line, for `specula --help`
    std::vector<FlagSpec> flags;
    /// The entry for `flag`, or nullptr.
    const FlagSpec* find(const std::string& flag) const;
};

/// Every verb, in the order `specula --help` lists them.
const std::vector<VerbSpec>& verbs();
/// The verb named `name`, or nullptr.
const VerbSpec* findVerb(const std::string& name);
/// The flags every rendering verb shares, alone (what `sweep --reference "FLAGS"` takes).
const VerbSpec& renderFlagsSpec();

/// "--help" or "-h".
bool isHelpFlag(const std::string& arg);
/// `specula VERB --help`: the usage lines, the summary, then one line per flag.
std::string verbHelp(const VerbSpec& verb);
/// `specula --help`: every verb's usage lines and summary.
std::string mainHelp();

}  // namespace specula::cli

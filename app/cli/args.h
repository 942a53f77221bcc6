#pragma once
/// Command-line parsing shared by the verbs: `--flag value` pairs, switches,
/// positionals, and strict number parsing with messages that name the flag.
/// Which flags a verb takes is its table in app/cli/flags.h.
#include <map>
#include <set>
#include <string>
#include <vector>

#include "app/cli/flags.h"
#include "core/render/settings.h"

namespace specula::cli {

struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values;                 // --flag value
    std::set<std::string> switches;                            // --flag
    std::map<std::string, std::vector<std::string>> repeated;  // FlagKind::Repeated, in order
    bool help = false;                                         // --help or -h was given

    bool has(const std::string& f) const { return values.count(f) || switches.count(f); }
    const std::string* get(const std::string& f) const {
        auto it = values.find(f);
        return it == values.end() ? nullptr : &it->second;
    }
};

/// Parses argv[first..] against `verb`'s flag table; anything else starting
/// with "--" is an error naming it. `--help` or `-h` stops the parse with
/// `help` set (the verb prints verbHelp and exits 0). Throws specula::Error.
Args parseArgs(int argc, char** argv, int first, const VerbSpec& verb);

int parseInt(const std::string& flag, const std::string& text, long lo, long hi);
float parseFloat(const std::string& flag, const std::string& text);
Vec3 parseVec3(const std::string& flag, const std::string& text);
Vec3d parsePoint(const std::string& flag, const std::string& text);

/// The flag table of verb `name`, which must exist (std::logic_error otherwise).
const VerbSpec& verbFlags(const std::string& name);
/// With --help given, prints `verb`'s help to stdout and returns true.
bool printHelp(const Args& a, const VerbSpec& verb);

/// Applies the render flags (renderFlagsSpec) to `s` and validates the result.
/// --allow-external-refs (a load option) sets the loader's process-wide
/// default instead.
void applyRenderFlags(const Args& a, RenderSettings& s);

}  // namespace specula::cli

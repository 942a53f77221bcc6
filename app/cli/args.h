#pragma once
/// Command-line parsing shared by the verbs: `--flag value` pairs, switches,
/// positionals, and strict number parsing with messages that name the flag.
#include "core/settings.h"

#include <map>
#include <set>
#include <string>
#include <vector>

namespace specula::cli {

struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values;  // --flag value
    std::set<std::string> switches;             // --flag

    bool has(const std::string& f) const { return values.count(f) || switches.count(f); }
    const std::string* get(const std::string& f) const {
        auto it = values.find(f);
        return it == values.end() ? nullptr : &it->second;
    }
};

/// `valueFlags` take a value, `switchFlags` do not; anything else starting
/// with "--" is an error naming it. Throws specula::Error.
Args parseArgs(int argc, char** argv, int first, const std::set<std::string>& valueFlags,
               const std::set<std::string>& switchFlags);

int parseInt(const std::string& flag, const std::string& text, long lo, long hi);
float parseFloat(const std::string& flag, const std::string& text);
Vec3 parseVec3(const std::string& flag, const std::string& text);
Vec3d parsePoint(const std::string& flag, const std::string& text);

/// The render flags every rendering verb accepts.
const std::set<std::string>& renderValueFlags();
const std::set<std::string>& renderSwitchFlags();
/// Applies them to `s` and validates the result. --allow-external-refs (a
/// load option) sets the loader's process-wide default instead.
void applyRenderFlags(const Args& a, RenderSettings& s);

}  // namespace specula::cli

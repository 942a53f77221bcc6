// `specula VERB --help` against the flag tables the parser validates with
// (app/cli/flags.h, compiled into this test binary too): every verb's help
// exits 0 and lists every flag of its table on a line of its own; the binary
// accepts every listed flag and refuses one that is not listed; and each
// verb's source reads only flags of its table and every flag of it, so a
// flag cannot be added to one without the other.
#include <gtest/gtest.h>

#include <fstream>
#include <future>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "app/cli/flags.h"
#include "tests/test_util.h"

using namespace specula;
using cli::FlagKind;
using cli::VerbSpec;

namespace {

struct HelpRun {
    int rc = -1;
    std::string out;
};

HelpRun runCli(const std::string& args) {
    HelpRun r;
    r.rc = test::runSpecula(args, &r.out);
    return r;
}

std::string prefixOf(const VerbSpec& v) {
    return v.name == "preset" ? std::string("preset save") : v.name;
}

/// Every flag of `verb` with a value where it needs one, then --help: the
/// parser must accept all of them before it reaches --help.
std::string allFlagsThenHelp(const VerbSpec& verb) {
    std::string args = prefixOf(verb);
    for (const cli::FlagSpec& f : verb.flags) args += " " + f.name + (f.kind == FlagKind::Switch ? "" : " 1");
    return args + " --help";
}

std::map<std::string, HelpRun>& cache() {
    static std::map<std::string, HelpRun> c;
    return c;
}

/// Runs the commands not run yet, all at once (each is mostly the process
/// start-up of ~270 shared libraries); run() then answers from the cache.
void prefetch(const std::vector<std::string>& commands) {
    std::map<std::string, std::future<HelpRun>> running;
    for (const std::string& c : commands)
        if (!cache().count(c) && !running.count(c))
            running.emplace(c, std::async(std::launch::async, [c] { return runCli(c); }));
    for (auto& [c, f] : running) cache()[c] = f.get();
}

const HelpRun& run(const std::string& command) {
    prefetch({command});
    return cache()[command];
}

std::vector<std::string> helpOfEveryVerb() {
    std::vector<std::string> c;
    for (const VerbSpec& v : cli::verbs()) c.push_back(v.name + " --help");
    return c;
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> v;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) v.push_back(l);
    return v;
}

/// The help line of `flag`: "  --name VALUE   help", or "" when there is none.
std::string helpLine(const std::string& help, const cli::FlagSpec& flag) {
    const std::string head = "  " + flag.name + (flag.value.empty() ? "" : " " + flag.value);
    for (const std::string& l : lines(help))
        if (l.compare(0, head.size(), head) == 0 && (l.size() == head.size() || l[head.size()] == ' ')) return l;
    return "";
}

std::string readSource(const std::string& rel) {
    std::ifstream f(test::sourcePath(rel));
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

/// Every flag a source file reads through Args: a.get("--x"), a.has("--x"), a.repeated["--x"].
std::set<std::string> flagsRead(const std::string& source) {
    static const std::regex use(R"re((?:\.get|\.has)\("(--[a-z0-9-]+)"\)|\.repeated\["(--[a-z0-9-]+)"\])re");
    std::set<std::string> found;
    for (std::sregex_iterator it(source.begin(), source.end(), use), end; it != end; ++it)
        found.insert((*it)[1].matched ? (*it)[1].str() : (*it)[2].str());
    return found;
}

}  // namespace

TEST(CliHelp, TheTableHasEveryVerbAndOneEntryPerFlag) {
    std::vector<std::string> names;
    for (const VerbSpec& v : cli::verbs()) names.push_back(v.name);
    EXPECT_EQ(names, (std::vector<std::string>{"render", "inspect", "info", "preset", "sweep", "bench", "merge",
                                               "export-pov", "compare-gl", "gui"}));
    for (const VerbSpec& v : cli::verbs()) {
        std::set<std::string> seen;
        for (const cli::FlagSpec& f : v.flags) {
            EXPECT_TRUE(seen.insert(f.name).second) << v.name << ": " << f.name << " twice";
            EXPECT_EQ(f.name.rfind("--", 0), 0u) << v.name << ": " << f.name;
            EXPECT_FALSE(f.help.empty()) << v.name << ": " << f.name << " has no help";
            EXPECT_EQ(f.help.find('\n'), std::string::npos) << v.name << ": " << f.name << ": one line";
            EXPECT_EQ(f.kind == FlagKind::Switch, f.value.empty()) << v.name << ": " << f.name;
        }
    }
}

TEST(CliHelp, EveryVerbsHelpExitsZeroAndListsEveryFlag) {
    std::vector<std::string> commands = helpOfEveryVerb();
    commands.insert(commands.end(), {"render -h", "help render", "bench -h", "help bench"});
    prefetch(commands);
    for (const VerbSpec& v : cli::verbs()) {
        SCOPED_TRACE(v.name);
        const HelpRun& r = run(v.name + " --help");
        ASSERT_EQ(r.rc, 0) << r.out;
        EXPECT_EQ(r.out.rfind("usage: specula " + v.name, 0), 0u) << r.out;
        for (const cli::FlagSpec& f : v.flags) {
            const std::string l = helpLine(r.out, f);
            EXPECT_FALSE(l.empty()) << "no line for " << f.name << " in\n" << r.out;
            EXPECT_NE(l.find(f.help), std::string::npos) << f.name << ": its help is not on its line: " << l;
        }
        EXPECT_NE(r.out.find("-h, --help"), std::string::npos) << r.out;
    }
    // -h is --help, and so is `specula help VERB`.
    for (const std::string verb : {"render", "bench"}) {
        const HelpRun& r = run(verb + " --help");
        EXPECT_EQ(run(verb + " -h").rc, 0);
        EXPECT_EQ(run(verb + " -h").out, r.out);
        EXPECT_EQ(run("help " + verb).rc, 0);
        EXPECT_EQ(run("help " + verb).out, r.out);
    }
}

TEST(CliHelp, FlagsByName) {
    prefetch(helpOfEveryVerb());
    // Independently of the table: a few flags users rely on, each on its verb's help.
    const std::map<std::string, std::vector<std::string>> expected{
        {"bench", {"  --vs-povray ", "  --culling ", "  --scaling ", "  --accel LIST ", "  --threads LIST "}},
        {"render", {"  --out IMAGE ", "  --timings FILE.json ", "  --spp N ", "  --no-headlight "}},
        {"sweep", {"  --vary KEY=V1,V2,... ", "  --reference PRESET|FLAGS "}},
        {"inspect", {"  --pixel X,Y ", "  --json "}},
        {"export-pov", {"  --out FILE.pov "}},
        {"gui", {"  --screenshot FILE ", "  --bench-edit "}},
    };
    for (const auto& [verb, needles] : expected) {
        const HelpRun& r = run(verb + " --help");
        ASSERT_EQ(r.rc, 0) << verb << ": " << r.out;
        for (const std::string& n : needles)
            EXPECT_NE(r.out.find(n), std::string::npos) << verb << ": no '" << n << "' in\n" << r.out;
    }
    // `info` takes no culling switches (it renders nothing).
    EXPECT_EQ(run("info --help").out.find("--no-cull"), std::string::npos) << run("info --help").out;
}

TEST(CliHelp, TopLevelHelpListsEveryVerb) {
    prefetch({"--help", "-h", "help", "help paint"});
    for (const char* args : {"--help", "-h", "help"}) {
        const HelpRun& r = run(args);
        ASSERT_EQ(r.rc, 0) << args << ": " << r.out;
        for (const VerbSpec& v : cli::verbs())
            EXPECT_NE(r.out.find("\n  " + v.name + " "), std::string::npos) << args << ": no verb " << v.name << " in\n"
                                                                            << r.out;
        EXPECT_NE(r.out.find("specula render SCENE --out IMAGE"), std::string::npos) << r.out;
    }
    const HelpRun& bad = run("help paint");
    EXPECT_EQ(bad.rc, 2) << bad.out;
    EXPECT_NE(bad.out.find("unknown verb 'paint'"), std::string::npos) << bad.out;
}

TEST(CliHelp, TheParserAcceptsEveryListedFlagAndRefusesOthers) {
    std::vector<std::string> commands{"render --cull-threshold", "sweep x.osgt --vary",
                                      "render x.osgt --no-headlight=1 --out x.png"};
    for (const VerbSpec& v : cli::verbs()) {
        commands.push_back(allFlagsThenHelp(v));
        commands.push_back(prefixOf(v) + " --shiny 3 --help");
    }
    prefetch(commands);
    for (const VerbSpec& v : cli::verbs()) {
        SCOPED_TRACE(v.name);
        // Every flag of the table parses (values are not checked before --help stops the parse).
        const HelpRun& all = run(allFlagsThenHelp(v));
        EXPECT_EQ(all.rc, 0) << all.out;
        EXPECT_EQ(all.out.rfind("usage: specula " + v.name, 0), 0u) << all.out;
        // A flag that is not in the table: today's error and exit code 1, before any help.
        const HelpRun& bad = run(prefixOf(v) + " --shiny 3 --help");
        EXPECT_EQ(bad.rc, 1) << bad.out;
        EXPECT_NE(bad.out.find("--shiny: unknown flag"), std::string::npos) << bad.out;
        EXPECT_NE(bad.out.find("specula " + v.name + " --help"), std::string::npos) << "names the help: " << bad.out;
    }
    // A value flag with no value, the repeated --vary too, and a switch given a value.
    const HelpRun& missing = run("render --cull-threshold");
    EXPECT_EQ(missing.rc, 1) << missing.out;
    EXPECT_NE(missing.out.find("--cull-threshold: needs a value"), std::string::npos) << missing.out;
    const HelpRun& vary = run("sweep x.osgt --vary");
    EXPECT_EQ(vary.rc, 1) << vary.out;
    EXPECT_NE(vary.out.find("--vary: needs a value (--vary KEY=V1,V2,...)"), std::string::npos) << vary.out;
    const HelpRun& sw = run("render x.osgt --no-headlight=1 --out x.png");
    EXPECT_EQ(sw.rc, 1) << sw.out;
    EXPECT_NE(sw.out.find("--no-headlight: takes no value"), std::string::npos) << sw.out;
}

TEST(CliHelp, EachVerbReadsExactlyTheFlagsOfItsTable) {
    // The render flags are read by applyRenderFlags; each verb's own by its source.
    const std::map<std::string, std::string> sources{{"render", "app/cli/render_cmd.cpp"},
                                                     {"inspect", "app/cli/inspect_cmd.cpp"},
                                                     {"info", "app/cli/info_cmd.cpp"},
                                                     {"preset", "app/cli/preset_cmd.cpp"},
                                                     {"sweep", "app/cli/sweep_cmd.cpp"},
                                                     {"bench", "app/cli/bench_cmd.cpp"},
                                                     {"merge", "app/cli/merge_cmd.cpp"},
                                                     {"export-pov", "app/cli/export_pov_cmd.cpp"},
                                                     {"compare-gl", "app/cli/compare_gl_cmd.cpp"},
                                                     {"gui", "app/gui/gui_command.cpp"}};
    std::set<std::string> renderTable;
    for (const cli::FlagSpec& f : cli::renderFlagsSpec().flags) renderTable.insert(f.name);
    const std::set<std::string> renderRead = flagsRead(readSource("app/cli/args.cpp"));
    EXPECT_EQ(renderRead, renderTable) << "applyRenderFlags reads exactly the render flags of the table";
    ASSERT_GT(renderRead.size(), 15u);
    for (const VerbSpec& v : cli::verbs()) {
        SCOPED_TRACE(v.name);
        ASSERT_TRUE(sources.count(v.name)) << "a verb without a known source file";
        const std::set<std::string> read = flagsRead(readSource(sources.at(v.name)));
        std::set<std::string> table;
        for (const cli::FlagSpec& f : v.flags) table.insert(f.name);
        for (const std::string& f : read) EXPECT_TRUE(table.count(f)) << f << " is read but not in the table";
        for (const std::string& f : table)
            if (!renderTable.count(f)) {
                EXPECT_TRUE(read.count(f)) << f << " is in the table but never read";
            }
    }
}

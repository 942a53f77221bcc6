#include "app/cli/flags.h"

#include <algorithm>

namespace specula::cli {

namespace {

using K = FlagKind;

/// The render settings every rendering verb takes (applyRenderFlags in app/cli/args.cpp).
std::vector<FlagSpec> renderFlags() {
    return {
        {"--preset", K::Value, "NAME|FILE", "start from a saved preset; every other flag overrides it"},
        {"--width", K::Value, "W", "image width in pixels (default 510)"},
        {"--height", K::Value, "H", "image height in pixels (default 302)"},
        {"--depth", K::Value, "D", "bounces after the primary hit, 0-64 (default 2)"},
        {"--threads", K::Value, "N", "worker threads; 0 = every hardware thread (default)"},
        {"--tile", K::Value, "T", "tile side in pixels handed to a worker at a time (default 16)"},
        {"--spp", K::Value, "N", "samples per pixel on a fixed Hammersley pattern (default 1: the pixel centre)"},
        {"--eye", K::Value, "X,Y,Z", "camera position (default: the scene's home view)"},
        {"--center", K::Value, "X,Y,Z", "point the camera looks at"},
        {"--up", K::Value, "X,Y,Z", "camera up direction"},
        {"--fovy", K::Value, "DEG", "vertical field of view in degrees"},
        {"--specular", K::Value, "phong|blinn", "specular model (default phong, GL's)"},
        {"--lighting", K::Value, "pixel|vertex",
         "evaluate the lighting at every hit, or at the triangle's vertices and interpolate, as GL does (default "
         "pixel)"},
        {"--viewer", K::Value, "local|gl",
         "the specular term's viewer: back along the ray, or GL's (the LightModel's local viewer, else infinite) "
         "(default local)"},
        {"--texgen", K::Value, "hit|vertex",
         "evaluate view-dependent texgen (sphere, reflection and normal maps) at every hit, or at the triangle's "
         "vertices and interpolate, as GL does, for the camera's rays (default hit)"},
        {"--accel", K::Value, "embree|kdtree|none", "ray accelerator (default embree)"},
        {"--mip", K::Value, "off|nearest|trilinear|aniso|gl",
         "texture minification filtering for every texture, or gl: each texture's own min filter, as the GL view "
         "(default off)"},
        {"--fresnel", K::Value, "exact|schlick", "Fresnel reflectance of glass (default exact)"},
        {"--shadow-through-glass", K::Value, "opaque|tinted",
         "shadow rays stop at glass, or pass tinted by its colour (default opaque)"},
        {"--shadow-through-alpha", K::Value, "opaque|transmit",
         "shadow rays stop at blended surfaces, or pass scaled by 1 - alpha (default transmit)"},
        {"--instancing", K::Value, "auto|off",
         "trace geometry shared by several node paths once, through instances (auto: with embree), or "
         "flatten every path (off; the OSG accelerators always flatten) (default auto)"},
        {"--no-headlight", K::Switch, "", "no headlight when the scene has no lights of its own"},
        {"--no-cull", K::Switch, "", "cast the shadow rays the exact culling rules would save"},
        {"--no-cull-spot", K::Switch, "", "cast shadow rays to spot lights whose cone misses the point"},
        {"--no-cull-back-facing", K::Switch, "", "cast shadow rays to lights behind the surface"},
        {"--cull-threshold", K::Value, "T", "drop lights whose unshadowed contribution stays below T (default 0: off)"},
        {"--allow-external-refs", K::Switch, "",
         "let the scene refer to files outside its folder and OSG_FILE_PATH (absolute paths, ../)"},
        {"--min-weight", K::Value, "W", "do not cast a secondary ray whose path weight falls below W (default 0: off)"},
        {"--aa", K::Value, "fixed|adaptive",
         "antialiasing: --spp on a fixed pattern, or adaptive corner subdivision (default fixed)"},
        {"--aa-threshold", K::Value, "T",
         "with --aa adaptive: subdivide where corner colours differ by more than T (default 0.1; 0: always)"},
        {"--aa-depth", K::Value, "D", "with --aa adaptive: subdivisions per pixel at most, 0-6 (default 2)"},
        {"--time", K::Value, "SECONDS",
         "simulation time the scene is posed at by OSG's update traversal (default 0: the viewer's first frame)"},
        {"--memory-budget-mb", K::Value, "MB",
         "refuse a scene whose flattened triangles are estimated above MB megabytes (default: 3/4 of physical memory)"},
    };
}

/// The render flags with `own` added; an entry of `own` with a render flag's
/// name replaces that flag's line (bench's --accel and --threads take lists).
std::vector<FlagSpec> withRender(std::vector<FlagSpec> own, const std::vector<std::string>& drop = {}) {
    std::vector<FlagSpec> all;
    for (FlagSpec& f : renderFlags()) {
        if (std::find(drop.begin(), drop.end(), f.name) != drop.end()) continue;
        auto mine = std::find_if(own.begin(), own.end(), [&](const FlagSpec& o) { return o.name == f.name; });
        if (mine != own.end()) {
            all.push_back(*mine);
            own.erase(mine);
        } else {
            all.push_back(f);
        }
    }
    own.insert(own.end(), all.begin(), all.end());
    return own;
}

std::vector<VerbSpec> makeVerbs() {
    std::vector<VerbSpec> v;
    v.push_back({"render",
                 {"render SCENE --out IMAGE [flags]"},
                 "render a scene to an image (.png .jpg .tiff; .exr .hdr keep the floats)",
                 withRender({
                     {"--out", K::Value, "IMAGE", "the image to write (required)"},
                     {"--timings", K::Value, "FILE.json", "also write the stage times and ray counts as JSON"},
                     {"--aov", K::Value, "depth|normal|albedo|object-id|rays|recursion|mip|time",
                      "write this per-pixel buffer instead of the colour image"},
                     {"--quiet", K::Switch, "", "no progress on stderr"},
                     {"--distributed", K::Switch, "",
                      "under mpirun: tiles over every rank from rank 0's queue; rank 0 writes (needs MPI)"},
                     {"--budget-ms", K::Value, "B",
                      "pick depth, spp, mip and culling predicted to give the least error within B ms, then render"},
                 })});
    v.push_back({"inspect",
                 {"inspect SCENE --pixel X,Y [flags]"},
                 "why one pixel has its colour: its ray tree with every term",
                 withRender({
                     {"--pixel", K::Value, "X,Y", "the pixel, Y = 0 the top row (required)"},
                     {"--json", K::Switch, "", "print the ray tree as JSON"},
                 })});
    v.push_back({"info",
                 {"info SCENE [flags]"},
                 "what a scene holds: counts, bounds, lights, materials, features",
                 withRender({{"--json", K::Switch, "", "print as JSON"}},
                            {"--no-cull", "--no-cull-spot", "--no-cull-back-facing"})});
    v.push_back({"preset",
                 {"preset save NAME [flags]", "preset list", "preset show NAME|FILE"},
                 "save, list or show render-settings presets (flags are for save)",
                 withRender({
                     {"--out", K::Value, "FILE", "save to this file instead of the user preset folder"},
                     {"--description", K::Value, "TEXT", "a line saved with the preset"},
                 })});
    v.push_back({"sweep",
                 {"sweep SCENE --vary KEY=V1,V2,... [--vary ...] [flags]"},
                 "render every combination of the varied settings, timed and compared with a reference",
                 withRender({
                     {"--vary", K::Repeated, "KEY=V1,V2,...", "a preset key and its values; repeat for more axes"},
                     {"--reference", K::Value, "PRESET|FLAGS",
                      "the reference render: a preset or \"--flag value ...\" (default spp 16, depth 8, mip aniso)"},
                     {"--repeat", K::Value, "N", "timed runs per combination (default 3)"},
                     {"--out", K::Value, "FILE.md|.csv|.json", "also write the table to this file"},
                     {"--plot", K::Value, "FILE.svg|.png", "also plot time against RMSE with the Pareto front"},
                     {"--quiet", K::Switch, "", "no progress on stderr"},
                     {"--distributed", K::Switch, "",
                      "rows over the ranks of an MPI job (also implied by mpirun -n N with N > 1; needs MPI)"},
                     {"--shard", K::Value, "I/N",
                      "run only part I of N (0-based; rows I, I+N, ...) and write it with --out PART.json"},
                     {"--metric", K::Value, "rmse|psnr|ssim|flip",
                      "the error the Pareto front is taken on (default rmse; higher PSNR and SSIM are better)"},
                     {"--error-maps", K::Value, "DIR",
                      "also write each row's FLIP heat map into DIR (PNG, one file per row, named by its settings)"},
                 })});
    v.push_back({"bench",
                 {"bench SCENE... [flags]", "bench SCENE --culling [flags]", "bench --scaling [flags]"},
                 "time prepare, build and render per accelerator and thread count; culling savings; scaling",
                 withRender({
                     {"--accel", K::Value, "LIST", "accelerators to compare, e.g. embree,kdtree,none (default embree)"},
                     {"--threads", K::Value, "LIST", "thread counts to compare, e.g. 1,2; 0 = every hardware thread"},
                     {"--repeat", K::Value, "N", "measured runs per configuration (default 3)"},
                     {"--out", K::Value, "FILE.md|.csv|.json", "also write the report to this file"},
                     {"--with-thesis", K::Switch, "", "add the thesis's published rows to the table"},
                     {"--vs-povray", K::Switch, "", "add POV-Ray rows for the same scene (needs povray on PATH)"},
                     {"--none-budget", K::Value, "SECONDS",
                      "seconds a full 'none' render may take before its rows are extrapolated (default 30)"},
                     {"--plot", K::Value, "FILE.svg|.png",
                      "also plot the table (stacked stage bars) or, with --scaling, the log-log fit"},
                     {"--quiet", K::Switch, "", "no progress on stderr"},
                     {"--distributed", K::Switch, "",
                      "the table's configurations over the ranks of an MPI job (also implied by mpirun -n N > 1)"},
                     {"--shard", K::Value, "I/N",
                      "measure only part I of N of the table (0-based) and write it with --out PART.json"},
                     {"--culling", K::Switch, "", "rays and time saved by each culling rule, for one SCENE"},
                     {"--thresholds", K::Value, "LIST", "with --culling: approximate-culling thresholds in (0, 1]"},
                     {"--min-weights", K::Value, "LIST",
                      "with --culling: also a row per --min-weight value in (0, 1] (secondary rays cut)"},
                     {"--scaling", K::Switch, "", "the scaling study over generated scenes (no SCENE)"},
                     {"--quick", K::Switch, "", "with --scaling: the small subset the tests use"},
                     {"--triangles", K::Value, "LIST", "with --scaling: triangle counts to generate"},
                     {"--resolutions", K::Value, "WxH,...", "with --scaling: image sizes"},
                     {"--floor", K::Switch, "",
                      "add a row casting the frame's primary and shadow rays with no shading, and the ratio to it"},
                 })});
    v.push_back({"merge",
                 {"merge PART.json... --out TABLE.md|.csv|.json"},
                 "join the part files of a sharded sweep or bench (--shard I/N) into its one table",
                 {
                     {"--out", K::Value, "TABLE.md|.csv|.json", "the table to write (required)"},
                     {"--metric", K::Value, "rmse|psnr|ssim|flip",
                      "a sweep's Pareto front on this error (default: the metric the shards were run with)"},
                 }});
    v.push_back({"export-pov",
                 {"export-pov SCENE --out FILE.pov [flags]"},
                 "write the scene as POV-Ray 3.7 input, its textures beside it",
                 withRender({{"--out", K::Value, "FILE.pov", "the POV-Ray scene to write (required)"},
                             {"--quiet", K::Switch, "", "no progress on stderr"}})});
    v.push_back({"compare-gl",
                 {"compare-gl SCENE [flags]"},
                 "draw a scene with OSG's GL pipeline and trace it from the same camera; measure the difference",
                 withRender({
                     {"--mip", K::Value, "off|nearest|trilinear|aniso|gl",
                      "texture minification filtering (default trilinear, as GL filters mip-mapped textures; gl: "
                      "each texture's own min filter)"},
                     {"--out", K::Value, "PREFIX", "write PREFIX-gl.png, PREFIX-traced.png and PREFIX-diff.png"},
                     {"--json", K::Switch, "", "print the figures as JSON"},
                 })});
    v.push_back({"gui",
                 {"gui [SCENE] [flags]"},
                 "the interactive workbench (also `specula` with no verb: on the bundled default scene)",
                 withRender({
                     {"--ini", K::Value, "FILE", "window layout file (default: the user's)"},
                     {"--no-ini", K::Switch, "", "start from the built-in layout and save none"},
                     {"--debug-ui", K::Switch, "", "add the ImGui demo window to the View menu (a debugging aid)"},
                     {"--window", K::Value, "WxH", "window size (default 1280x800)"},
                     {"--pick", K::Value, "X,Y", "inspect this pixel once the first render is done"},
                     {"--screenshot", K::Value, "FILE", "after the first render, save the window and exit"},
                     {"--save-result", K::Value, "FILE", "after the first render, save the traced image and exit"},
                     {"--save-gl", K::Value, "FILE", "after the first render, save the GL view and exit"},
                     {"--layout-json", K::Value, "FILE", "after the first render, save where the views are and exit"},
                     {"--frames", K::Value, "N", "frames to draw after the first render before saving (default 3)"},
                     {"--timeout", K::Value, "SECONDS", "give up (exit 1) after this long (default 120)"},
                     {"--bench-edit", K::Switch, "", "measure edit-to-image latency, print medians, exit"},
                     {"--bench-repeat", K::Value, "N", "with --bench-edit: edits to time (default 20)"},
                     {"--bench-edit-mode", K::Value, "light|transform", "with --bench-edit: the edit timed (light)"},
                 })});
    return v;
}

}  // namespace

const FlagSpec* VerbSpec::find(const std::string& flag) const {
    for (const FlagSpec& f : flags)
        if (f.name == flag) return &f;
    return nullptr;
}

const std::vector<VerbSpec>& verbs() {
    static const std::vector<VerbSpec> v = makeVerbs();
    return v;
}

const VerbSpec* findVerb(const std::string& name) {
    for (const VerbSpec& v : verbs())
        if (v.name == name) return &v;
    return nullptr;
}

const VerbSpec& renderFlagsSpec() {
    static const VerbSpec v{"render flags", {}, "", renderFlags()};
    return v;
}

bool isHelpFlag(const std::string& arg) {
    return arg == "--help" || arg == "-h";
}

std::string verbHelp(const VerbSpec& verb) {
    std::string o;
    for (size_t i = 0; i < verb.usage.size(); ++i)
        o += std::string(i == 0 ? "usage: " : "       ") + "specula " + verb.usage[i] + "\n";
    o += "\n" + verb.summary + "\n\nflags:\n";
    std::vector<std::pair<std::string, std::string>> lines;
    for (const FlagSpec& f : verb.flags) lines.emplace_back(f.name + (f.value.empty() ? "" : " " + f.value), f.help);
    lines.emplace_back("-h, --help", "print this help and exit");
    size_t width = 0;
    for (const auto& l : lines) width = std::max(width, l.first.size());
    width = std::min<size_t>(width, 28);  // a longer flag pushes only its own help along
    for (const auto& [left, help] : lines)
        o += "  " + left + std::string(left.size() < width ? width - left.size() : 0, ' ') + "  " + help + "\n";
    return o;
}

std::string mainHelp() {
    std::string o = "specula — a Whitted ray tracer over OpenSceneGraph scenes\n\n";
    for (const VerbSpec& v : verbs()) {
        o += "  " + v.name + std::string(v.name.size() < 11 ? 11 - v.name.size() : 1, ' ') + v.summary + "\n";
        for (const std::string& u : v.usage) o += "             specula " + u + "\n";
    }
    o += "  help       this list (`specula help VERB` = `specula VERB --help`)\n\n"
         "`specula VERB --help` lists a verb's flags.\n";
    return o;
}

}  // namespace specula::cli

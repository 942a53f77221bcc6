#include "app/gui/command_line.h"

#include <cctype>
#include <filesystem>

#include "app/gui/app_state.h"
#include "eval/format.h"

namespace specula::gui {

namespace {

// %.17g gives back the same double, %.9g the same float.
std::string point(Vec3d v) {
    return text::fmtList("%.17g", {v.x, v.y, v.z});
}

std::string vec(Vec3 v) {
    return text::fmtList("%.9g", {double(v.x), double(v.y), double(v.z)});
}

std::string real(float f) {
    return text::fmt("%.9g", double(f));
}

}  // namespace

std::string shellQuote(const std::string& w) {
    bool plain = !w.empty();
    for (char c : w)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string("_./,=+-:@%").find(c) != std::string::npos))
            plain = false;
    if (plain) return w;
    std::string q = "'";
    for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

namespace {

/// Every setting that changes the image, and the camera, as flags.
std::string settingsFlags(const RenderSettings& s) {
    std::string c;
    auto flag = [&](const char* name, const std::string& value) {
        c += std::string(" ") + name + " " + shellQuote(value);
    };
    flag("--width", std::to_string(s.width));
    flag("--height", std::to_string(s.height));
    flag("--depth", std::to_string(s.depth));
    flag("--spp", std::to_string(s.spp));
    flag("--tile", std::to_string(s.tileSize));
    flag("--mip", toString(s.mip));
    flag("--specular", toString(s.specular));
    flag("--fresnel", toString(s.fresnel));
    flag("--lighting", toString(s.lighting));
    flag("--viewer", toString(s.viewer));
    flag("--texgen", toString(s.texgen));
    flag("--shadow-through-glass", toString(s.glassShadows));
    flag("--shadow-through-alpha", toString(s.alphaShadows));
    if (!s.headlight) c += " --no-headlight";
    if (!s.cullExact) c += " --no-cull";
    if (!s.cullSpotCone) c += " --no-cull-spot";
    if (!s.cullBackFacing) c += " --no-cull-back-facing";
    if (s.cullThreshold != 0.f) flag("--cull-threshold", real(s.cullThreshold));
    if (s.minWeight != 0.f) flag("--min-weight", real(s.minWeight));
    if (s.aa != AaMode::Fixed) {
        flag("--aa", toString(s.aa));
        flag("--aa-threshold", real(s.aaThreshold));
        flag("--aa-depth", std::to_string(s.aaDepth));
    }
    if (s.camera.eye) flag("--eye", point(*s.camera.eye));
    if (s.camera.center) flag("--center", point(*s.camera.center));
    if (s.camera.up) flag("--up", vec(*s.camera.up));
    if (s.camera.fovyDeg) flag("--fovy", real(*s.camera.fovyDeg));
    if (s.time != 0) flag("--time", text::fmt("%.17g", s.time));
    if (s.instancing != InstancingMode::Auto) flag("--instancing", toString(s.instancing));
    return c;
}

}  // namespace

std::string renderCommandLine(const std::string& program, const std::string& scene, const RenderSettings& s,
                              const std::string& out, double budgetMs) {
    // The thread count changes no pixel (every pixel is computed on its own), so it is left out
    // unless a budget's choice depends on it.
    std::string budget;
    if (budgetMs > 0) {
        budget = " --budget-ms " + text::fmt("%.17g", budgetMs);
        if (s.threads > 0) budget += " --threads " + std::to_string(s.threads);
    }
    return shellQuote(program) + " render " + shellQuote(scene) + " --accel " + toString(s.accel) + settingsFlags(s) +
           budget + " --out " + shellQuote(out);
}

std::string benchCommandLine(const std::string& program, const std::string& scene, const RenderSettings& s,
                             const std::vector<AccelKind>& accels, const std::vector<int>& threads, int repeat,
                             const std::string& out) {
    std::string a, t;
    for (AccelKind k : accels) a += (a.empty() ? "" : ",") + std::string(toString(k));
    for (int n : threads) t += (t.empty() ? "" : ",") + std::to_string(n);
    std::string c = shellQuote(program) + " bench " + shellQuote(scene) + " --accel " + a + " --threads " + t +
                    " --repeat " + std::to_string(repeat) + settingsFlags(s);
    if (!out.empty()) c += " --out " + shellQuote(out);
    return c;
}

std::string viewCommandLine(const AppState& app, const std::string& out) {
    if (!app.doc) return "";
    std::error_code ec;
    const std::string scene = std::filesystem::absolute(app.doc->path, ec).string();
    return renderCommandLine(app.program, ec ? app.doc->path : scene, app.live, out, app.liveBudgetMs);
}

}  // namespace specula::gui

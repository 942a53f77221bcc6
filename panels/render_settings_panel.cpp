#include "panels/render_settings_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include "app/gui/command_line.h"
#include "app/gui/layout.h"
#include "app/gui/widgets.h"
#include "core/base/thread_pool.h"
#include "core/render/preset.h"

namespace specula::gui::render_settings_panel {

namespace {

template <typename E, size_t N>
bool enumCombo(const char* label, E& value, const E (&values)[N]) {
    int current = 0;
    for (size_t i = 0; i < N; ++i)
        if (values[i] == value) current = int(i);
    bool changed = false;
    if (ImGui::BeginCombo(label, toString(values[current]))) {
        for (size_t i = 0; i < N; ++i) {
            bool sel = int(i) == current;
            if (ImGui::Selectable(toString(values[i]), sel)) {
                value = values[i];
                changed = true;
            }
            if (sel) ImGui::SetItemDefaultFocus();
        }
        ImGui::EndCombo();
    }
    return changed;
}

/// The hovered setting's command-line flag (the same setting in `specula render`).
void flagTip(const char* flag) {
    settingTip(flag);
}

struct PresetList {
    std::vector<std::string> names;
    bool loaded = false;
};
PresetList g_presets;  // read from disk on first use and on "Rescan"

void drawPresets(AppState& app, Commands& cmd) {
    if (!g_presets.loaded) {
        try {
            g_presets.names = listPresets();
        } catch (const std::exception& e) {
            app.log.error(e.what());
        }
        g_presets.loaded = true;
    }
    if (ImGui::BeginCombo("preset", "apply a preset...")) {
        for (const std::string& n : g_presets.names)
            if (ImGui::Selectable(n.c_str())) cmd.applyPreset(n);
        if (g_presets.names.empty()) ImGui::TextDisabled("no presets found");
        ImGui::EndCombo();
    }
    flagTip("--preset NAME; a preset with a camera also sets the view");
    sameLineIfFits(buttonWidth("Rescan"));
    if (ImGui::SmallButton("Rescan")) g_presets.loaded = false;
    noteAction();
    ImGui::InputText("##presetname", &app.presetName);
    noteAction();  // the name "Save as preset" writes
    sameLineIfFits(buttonWidth("Save as preset"));
    if (ImGui::SmallButton("Save as preset")) {
        cmd.savePreset(app.presetName);
        g_presets.loaded = false;
    }
    noteAction();
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("Every setting and the camera, as `specula preset save NAME` writes them");
    if (ImGui::SmallButton("Copy as command line") && app.doc) {
        app.commandLine = viewCommandLine(app, baseName(app.doc->path) + ".png");
        ImGui::SetClipboardText(app.commandLine.c_str());
    }
    noteAction();
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("The view (camera and settings) as a `specula render` command, to the clipboard");
    if (!app.commandLine.empty()) {
        ImGui::PushTextWrapPos(0.f);
        ImGui::TextDisabled("%s", app.commandLine.c_str());
        ImGui::PopTextWrapPos();
    }
}

void drawResolution(RenderSettings& s) {
    int size[2] = {s.width, s.height};
    const bool sizeEntered = ImGui::InputInt2("resolution", size, ImGuiInputTextFlags_EnterReturnsTrue);
    flagTip("--width W --height H (Enter applies)");
    if (sizeEntered) {
        s.width = size[0];
        s.height = size[1];
    }
    struct R {
        const char* name;
        int w, h;
    };
    static const R kSizes[] = {{"320x180", 320, 180},
                               {"510x302 (thesis)", 510, 302},
                               {"640x360", 640, 360},
                               {"1280x720", 1280, 720},
                               {"1920x1080", 1920, 1080}};
    for (size_t i = 0; i < sizeof kSizes / sizeof kSizes[0]; ++i) {
        if (i) sameLineIfFits(buttonWidth(kSizes[i].name));
        if (ImGui::SmallButton(kSizes[i].name)) {
            s.width = kSizes[i].w;
            s.height = kSizes[i].h;
        }
        const std::string tip = "--width " + std::to_string(kSizes[i].w) + " --height " + std::to_string(kSizes[i].h);
        flagTip(tip.c_str());
    }
}

void drawStatus(AppState& app, Commands& cmd) {
    const RenderProgress& p = app.progress;
    float f = p.tilesTotal ? float(p.tilesDone) / float(p.tilesTotal) : 0.f;
    std::string text = std::string(toString(p.state));
    if (p.passScale > 1) text += " (1/" + std::to_string(p.passScale) + " preview)";
    ImGui::ProgressBar(p.state == RenderState::Done ? 1.f : f, ImVec2(-1, 0), text.c_str());
    noteControl("render progress");
    if (ImGui::Button("Restart render")) cmd.restartRender();
    noteControl("Restart render");
    noteAction();
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) cmd.cancelRender();
    noteControl("Cancel render");
    noteAction();
    if (p.job) {
        sameLineIfFits(ImGui::CalcTextSize("job 0000, BVH reused").x);
        ImGui::TextDisabled("job %llu, BVH %s", (unsigned long long)p.job, p.accelReused ? "reused" : "built");
    }
}

/// A short note in the warning colour, the whole warning as its tooltip; nothing when empty.
void drawNote(const std::string& note, const std::string& warning) {
    if (note.empty()) return;
    ImGui::PushTextWrapPos(0.f);
    ImGui::TextColored(ImVec4(1, 0.75f, 0.3f, 1), "%s", note.c_str());
    ImGui::PopTextWrapPos();
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", warning.c_str());
}

}  // namespace

std::string specularNote(const AppState& app) {
    if (app.edit.specular != SpecularModel::Phong || app.phongSpecularNote.empty()) return {};
    return "the GL view draws this scene's broad highlights differently (blinn draws them as it does)";
}

std::string lightingNote(const AppState& app) {
    if (app.edit.lighting != LightingAt::Pixel || app.perPixelLightingNote.empty()) return {};
    return "the GL view lights this scene's coarse triangles at their vertices (vertex draws them as it does)";
}

std::string mipNote(const AppState& app) {
    if (app.edit.mip != MipMode::Off || app.mipFilterNote.empty()) return {};
    return "the GL view filters this scene's minified textures with their own min filter (gl does as it does)";
}

std::string texgenNote(const AppState& app) {
    if (app.edit.texgen != TexgenAt::Hit || app.texgenNote.empty()) return {};
    return "the GL view generates this scene's sphere or reflection maps at the vertices (vertex does as it does)";
}

std::string viewerNote(const AppState& app) {
    if (app.edit.viewer != ViewerModel::Local || app.localViewerNote.empty()) return {};
    return "the GL view sees this scene's highlights from afar (gl draws them as it does)";
}

void draw(AppState& app, Commands& cmd) {
    if (!ImGui::Begin("Render Settings", &app.panels.renderSettings)) {
        ImGui::End();
        return;
    }
    RenderSettings& s = app.edit;
    // Progress and restart first: they stay on screen however short the window.
    drawStatus(app, cmd);
    ImGui::Separator();
    pushItemWidthForLabel("samples/pixel", true);
    drawPresets(app, cmd);
    drawResolution(s);
    ImGui::SliderInt("depth", &s.depth, 0, 16);
    flagTip("--depth N");
    helpMarker(
        "Bounces after the primary hit (mirror and glass). Default 2, as the thesis. Ctrl+click to type up to 64.");
    ImGui::SliderInt("samples/pixel", &s.spp, 1, 64);
    flagTip("--spp N");
    int hw = ThreadPool::hardwareThreads();
    ImGui::SliderInt("threads", &s.threads, 0, std::max(hw * 2, 2));
    flagTip("--threads N");
    helpMarker("0: one per hardware thread.");
    ImGui::SliderInt("tile size", &s.tileSize, 4, 128);
    flagTip("--tile N");

    static const AccelKind kAccels[] = {AccelKind::Embree, AccelKind::KdTree, AccelKind::None};
    enumCombo("accelerator", s.accel, kAccels);
    flagTip("--accel embree|kdtree|none");
    helpMarker(
        "embree: Embree BVH. kdtree / none: OSG's intersection visitor with or without kd-trees "
        "(the thesis's two paths; far slower).");
    static const MipMode kMips[] = {MipMode::Off, MipMode::Nearest, MipMode::Trilinear, MipMode::Aniso, MipMode::Gl};
    enumCombo("mip mode", s.mip, kMips);
    flagTip("--mip off|nearest|trilinear|aniso|gl");
    helpMarker(
        "One filter for every texture, to compare their cost and look; gl: each texture's own min filter, as the "
        "GL view draws it.");
    drawNote(mipNote(app), app.mipFilterNote);
    static const SpecularModel kSpecs[] = {SpecularModel::Phong, SpecularModel::Blinn};
    enumCombo("specular", s.specular, kSpecs);
    flagTip("--specular phong|blinn");
    helpMarker("phong: the thesis's reflection vector. blinn: GL's half vector, as the GL view shows.");
    drawNote(specularNote(app), app.phongSpecularNote);
    static const LightingAt kLighting[] = {LightingAt::Pixel, LightingAt::Vertex};
    enumCombo("lighting at", s.lighting, kLighting);
    flagTip("--lighting pixel|vertex");
    helpMarker(
        "pixel: the lighting equation at every hit (the thesis's). vertex: at the triangle's vertices, the "
        "colours interpolated, as the GL view draws (Gouraud); shadows still per hit.");
    drawNote(lightingNote(app), app.perPixelLightingNote);
    static const ViewerModel kViewers[] = {ViewerModel::Local, ViewerModel::Gl};
    enumCombo("viewer", s.viewer, kViewers);
    flagTip("--viewer local|gl");
    helpMarker(
        "local: highlights seen from the ray's origin. gl: GL's viewer, infinite unless the scene's LightModel "
        "says local, for what the camera sees. With vertex and blinn the trace draws as the GL view does.");
    drawNote(viewerNote(app), app.localViewerNote);
    static const TexgenAt kTexgen[] = {TexgenAt::Hit, TexgenAt::Vertex};
    enumCombo("texgen at", s.texgen, kTexgen);
    flagTip("--texgen hit|vertex");
    helpMarker(
        "View-dependent texgen (sphere, reflection and normal maps) of what the camera sees. hit: at every hit, the "
        "true reflection. vertex: at the triangle's vertices, the coordinates interpolated, as the GL view draws.");
    drawNote(texgenNote(app), app.texgenNote);
    static const FresnelModel kFresnel[] = {FresnelModel::Exact, FresnelModel::Schlick};
    enumCombo("fresnel", s.fresnel, kFresnel);
    flagTip("--fresnel exact|schlick");
    static const GlassShadows kGlass[] = {GlassShadows::Opaque, GlassShadows::Tinted};
    enumCombo("glass shadows", s.glassShadows, kGlass);
    flagTip("--shadow-through-glass opaque|tinted");
    ImGui::Checkbox("headlight", &s.headlight);
    flagTip("--no-headlight turns it off");
    static const AaMode kAa[] = {AaMode::Fixed, AaMode::Adaptive};
    enumCombo("antialiasing", s.aa, kAa);
    flagTip("--aa fixed|adaptive");
    helpMarker(
        "fixed: samples/pixel on a fixed pattern. adaptive: one sample per pixel corner, squares whose corners "
        "differ subdivided (POV-Ray's method 2).");
    if (s.aa == AaMode::Adaptive) {
        ImGui::SliderFloat("aa threshold", &s.aaThreshold, 0.f, 1.f, "%.3f");
        flagTip("--aa-threshold T");
        ImGui::SliderInt("aa depth", &s.aaDepth, 0, kMaxAaDepth);
        flagTip("--aa-depth D");
    }
    ImGui::SliderFloat("min weight", &s.minWeight, 0.f, 0.2f, "%.4f");
    flagTip("--min-weight W");
    helpMarker("Adaptive depth: a mirror or glass ray whose path weight is below this is not traced. 0: off.");
    ImGui::InputDouble("budget [ms]", &app.budgetMs, 0, 0, "%.1f");
    flagTip("--budget-ms B (0: off)");
    helpMarker(
        "Picks depth, samples or adaptive antialiasing, mip mode, culling and min weight predicted to give the least "
        "error within B ms (a calibration, "
        "cached per scene), previews, then refines until B ms are spent, keeping the best image so far.");
    if (!app.progress.budget.empty()) {
        ImGui::PushTextWrapPos(0.f);
        ImGui::TextDisabled("budget: %s%s", app.progress.budget.c_str(),
                            app.progress.budgetStopped ? "; stopped at the budget" : "");
        ImGui::PopTextWrapPos();
    }

    if (!app.settingsError.empty()) {
        ImGui::PushTextWrapPos(0.f);
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", app.settingsError.c_str());
        ImGui::PopTextWrapPos();
    }
    if (app.userCamera) {
        ImGui::TextDisabled("camera: follows the GL view");
        ImGui::SameLine();
        if (ImGui::SmallButton("Home")) cmd.resetCamera();
        noteAction();
    }
    ImGui::PopItemWidth();
    ImGui::End();
}

}  // namespace specula::gui::render_settings_panel

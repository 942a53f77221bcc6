// Session: reproducible views (presets with a camera, the view as a command line).
#include <filesystem>

#include "app/gui/command_line.h"
#include "app/gui/session.h"
#include "core/base/error.h"
#include "core/render/preset.h"

namespace specula::gui {

bool Session::applyPreset(const std::string& nameOrFile) {
    RenderSettings s = m_state.edit;
    s.camera = CameraOverride{};  // what the preset sets, alone
    try {
        loadPreset(nameOrFile, s);
    } catch (const std::exception& e) {
        m_state.settingsError = e.what();
        m_state.log.error(e.what());
        return false;
    }
    const CameraOverride given = s.camera;
    const bool hasCamera = given.eye || given.center || given.up || given.fovyDeg;
    CameraOverride c = m_state.live.camera;
    if (given.eye) c.eye = given.eye;
    if (given.center) c.center = given.center;
    if (given.up) c.up = given.up;
    if (given.fovyDeg) c.fovyDeg = given.fovyDeg;
    s.camera = c;
    m_state.edit = s;
    m_state.log.info("preset " + nameOrFile + " applied" + (hasCamera ? " (with its camera)" : ""));
    if (!hasCamera) return true;  // update() applies the settings
    m_state.live.camera = c;
    if (c.eye && c.center && c.up && c.fovyDeg) m_state.userCamera = true;
    ++m_state.cameraVersion;
    const uint64_t job = m_lastJob;
    applySettingsEdit();
    if (m_lastJob == job) {
        sceneEdited(EditScope::Camera, "preset camera");
    } else if (m_state.doc) {
        m_state.edits.record("preset camera", m_state.doc->root.get(), false, m_state.live.camera, m_state.userCamera,
                             nowSeconds());
    }
    return true;
}

bool Session::savePreset(const std::string& name) {
    if (name.empty() || name.find('/') != std::string::npos || name[0] == '.') {
        m_state.log.error("save preset: '" + name + "' is not a preset name (no '/', not starting with '.')");
        return false;
    }
    const std::string dir = userPresetDir();
    const std::string path = dir + "/" + name + ".json";
    try {
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec) throw Error(dir + ": cannot create the preset folder: " + ec.message());
        writeTextFileAtomic(path, presetJson(m_state.live, "saved from the workbench").dump(2) + "\n");
    } catch (const std::exception& e) {
        m_state.log.error(e.what());
        return false;
    }
    m_state.log.info("saved preset '" + name + "' (settings and camera) to " + path);
    return true;
}

std::string Session::commandLine(const std::string& out) const {
    return viewCommandLine(m_state, out);
}

}  // namespace specula::gui

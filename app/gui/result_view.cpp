#include "app/gui/result_view.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <osg/GL>

#include "app/gui/file_actions.h"
#include "app/gui/widgets.h"
#include "eval/gl_compare.h"

namespace specula::gui {

std::string aovValueText(const AovBuffers& b, AovKind kind, int x, int y, const RenderScene* scene) {
    const size_t i = b.index(x, y);
    char t[256];
    switch (kind) {
        case AovKind::Depth:
            if (std::isinf(b.depth[i])) return "depth: miss";
            std::snprintf(t, sizeof t, "depth %.6g", b.depth[i]);
            return t;
        case AovKind::Normal: {
            const Vec3 n = b.normal[i];
            std::snprintf(t, sizeof t, "normal %.4f %.4f %.4f", n.x, n.y, n.z);
            return t;
        }
        case AovKind::Albedo: {
            const Vec3 a = b.albedo[i];
            std::snprintf(t, sizeof t, "albedo %.4f %.4f %.4f", a.x, a.y, a.z);
            return t;
        }
        case AovKind::ObjectId: {
            const int id = b.objectId[i];
            if (id < 0) return "object-id 0 (miss)";
            std::string s = "object-id " + std::to_string(id + 1);
            if (scene && size_t(id) < scene->drawables.size()) s += " " + scene->drawables[size_t(id)].pathString();
            return s;
        }
        case AovKind::Rays:
            return "rays " + std::to_string(b.rays[i]);
        case AovKind::Recursion:
            return "recursion " + std::to_string(b.recursion[i]) + " of " + std::to_string(b.depthLimit);
        case AovKind::Mip:
            if (b.mip[i] < 0) return "mip: no texture";
            std::snprintf(t, sizeof t, "mip %.3f", b.mip[i]);
            return t;
        case AovKind::Time:
            std::snprintf(t, sizeof t, "time %.0f ns", b.timeNs[i]);
            return t;
    }
    return "";
}

ResultView::~ResultView() {
    for (unsigned id : {m_texture, m_heatTexture})
        if (id) {
            GLuint t = id;
            glDeleteTextures(1, &t);
        }
}

void ResultView::uploadHeatMap(const AppState& app, const glview::GlSceneView& gl, bool glDrew) {
    if (app.view.compare != CompareMode::HeatMap) {
        m_heatValid = false;
        return;
    }
    const Image& img = app.result;
    if (img.width == 0 || img.width != gl.width() || img.height != gl.height()) {
        m_heatValid = false;
        return;
    }
    if (m_heatValid && !glDrew && m_heatUploads == m_uploadedRects) return;
    std::vector<uint8_t> rgb;
    if (!gl.readColorBytes(rgb)) return;
    // The workbench knows no traced coverage here: every pixel is compared,
    // so geometry on one side only shows as its difference from the background.
    const size_t n = size_t(img.width) * size_t(img.height);
    TracedPixelClasses all;
    all.width = img.width;
    all.height = img.height;
    all.coverage.assign(n, 1);
    all.direct.assign(n, 1);
    const GlComparison c = compareWithGl(rgb, all.coverage, img, all);
    const std::vector<uint8_t> bytes = toRGB8(c.heatMap);
    if (!m_heatTexture) {
        GLuint t = 0;
        glGenTextures(1, &t);
        m_heatTexture = t;
    }
    glBindTexture(GL_TEXTURE_2D, m_heatTexture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, img.width, img.height, 0, GL_RGB, GL_UNSIGNED_BYTE, bytes.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, 0);
    m_heatUploads = m_uploadedRects;
    m_heatValid = true;
}

void ResultView::uploadRect(const Image& img, const TileRect& r, float gain) {
    const int w = r.x1 - r.x0, h = r.y1 - r.y0;
    if (w <= 0 || h <= 0) return;
    m_staging.resize(size_t(w) * size_t(h) * 3);
    uint8_t* out = m_staging.data();
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            const Vec3& v = img.at(x, y);
            // gain 1 (0 EV) gives exactly the bytes `specula render` writes.
            *out++ = toByte(v.x * gain);
            *out++ = toByte(v.y * gain);
            *out++ = toByte(v.z * gain);
        }
    glTexSubImage2D(GL_TEXTURE_2D, 0, r.x0, r.y0, w, h, GL_RGB, GL_UNSIGNED_BYTE, m_staging.data());
    ++m_uploadedRects;
    m_uploadedPixels += uint64_t(w) * uint64_t(h);
}

void ResultView::upload(AppState& app) {
    // The selected AOV buffer once it has been computed (the colour until
    // then), else the colour with the exposure applied.
    const bool aov = app.view.buffer && app.aov.shown.width > 0;
    const Image& img = aov ? app.aov.shown : app.result;
    if (img.width == 0 || img.height == 0) {
        app.resultDirty.clear();
        return;
    }
    bool full = false;
    if (!m_texture) {
        GLuint t = 0;
        glGenTextures(1, &t);
        m_texture = t;
    }
    // Texture row 0 = image row 0 (the top): drawn with v from 0 at the top.
    glBindTexture(GL_TEXTURE_2D, m_texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
    if (img.width != m_width || img.height != m_height) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, img.width, img.height, 0, GL_RGB, GL_UNSIGNED_BYTE, nullptr);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        m_width = img.width;
        m_height = img.height;
        full = true;
    }
    if (aov != m_showingAov) {
        m_showingAov = aov;
        full = true;
    }
    if (aov && app.aov.version != m_aovVersion) {
        m_aovVersion = app.aov.version;
        full = true;
    }
    if (!aov && app.view.exposure != m_exposure) {
        m_exposure = app.view.exposure;
        full = true;
    }
    // AOV pictures are shown as `specula render --aov` writes them (no exposure).
    const float gain = aov ? 1.f : std::exp2(m_exposure);
    if (full) {
        uploadRect(img, {0, 0, img.width, img.height}, gain);
    } else if (!aov) {
        for (const TileRect& r : app.resultDirty) {
            TileRect c{std::max(r.x0, 0), std::max(r.y0, 0), std::min(r.x1, img.width), std::min(r.y1, img.height)};
            uploadRect(img, c, gain);
        }
    }
    // Colour tiles that arrive while a buffer is shown are uploaded in full
    // when the colour comes back.
    app.resultDirty.clear();
    glBindTexture(GL_TEXTURE_2D, 0);
}

bool ResultView::readTexture(std::vector<uint8_t>& rgb, int& width, int& height) const {
    if (!m_texture) return false;
    width = m_width;
    height = m_height;
    rgb.resize(size_t(width) * size_t(height) * 3);
    glBindTexture(GL_TEXTURE_2D, m_texture);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
    glBindTexture(GL_TEXTURE_2D, 0);
    return true;
}

void ResultView::drawWindow(AppState& app, Commands& cmd, unsigned glTexture, int glWidth, int glHeight) {
    if (!ImGui::Begin("Result", &app.panels.result)) {
        ImGui::End();
        return;
    }
    ViewOptions& v = app.view;
    static const char* kModes[] = {"traced", "GL view", "side by side", "wipe", "heat map"};
    int mode = int(v.compare);
    ImGui::SetNextItemWidth(110);
    if (ImGui::Combo("##mode", &mode, kModes, 5)) v.compare = CompareMode(mode);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "heat map: |GL - traced| per pixel, largest channel (black equal, mid 48/255, white 96/255 or more); "
            "figures: specula compare-gl");
    ImGui::SameLine();
    // Colour | depth | normal | albedo | object-id | rays | recursion | mip
    int buffer = v.buffer ? 1 + int(*v.buffer) : 0;
    ImGui::SetNextItemWidth(100);
    if (ImGui::BeginCombo("##buffer", buffer ? toString(*v.buffer) : "Colour")) {
        if (ImGui::Selectable("Colour", buffer == 0)) v.buffer.reset();
        for (AovKind k : allAovs())
            if (ImGui::Selectable(toString(k), buffer == 1 + int(k))) v.buffer = k;
        ImGui::EndCombo();
    }
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    ImGui::SliderFloat("EV", &v.exposure, -6.f, 6.f, "%.1f");
    if (ImGui::IsItemClicked(ImGuiMouseButton_Right)) v.exposure = 0;
    ImGui::SameLine();
    if (ImGui::SmallButton("fit")) v.zoom = 0, v.panX = v.panY = 0;
    ImGui::SameLine();
    if (ImGui::SmallButton("1:1")) v.zoom = 1;
    ImGui::SameLine();
    if (ImGui::SmallButton("2:1")) v.zoom = 2;
    ImGui::SameLine();
    if (ImGui::SmallButton("Save image...")) openFileDialog(app, FileAction::SaveImage);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("What the view shows (the colour or the buffer), to a file you choose");

    if (!app.hasScene()) {
        ImGui::TextDisabled("No scene loaded");
        ImGui::End();
        return;
    }
    if (!m_texture || m_width == 0) {
        ImGui::TextDisabled("Waiting for the first tiles...");
        ImGui::End();
        return;
    }
    // Heat-mapped buffers get their colour map and range.
    if (v.buffer && (*v.buffer == AovKind::Rays || *v.buffer == AovKind::Time) && app.aov.buffers) {
        const AovBuffers& b = *app.aov.buffers;
        double most = 0;
        if (*v.buffer == AovKind::Rays)
            for (uint32_t r : b.rays) most = std::max(most, double(r));
        else
            for (float t : b.timeNs) most = std::max(most, double(t));
        ImDrawList* bar = ImGui::GetWindowDrawList();
        const ImVec2 p = ImGui::GetCursorScreenPos();
        const float w = 160.f, h = ImGui::GetTextLineHeight();
        for (int i = 0; i < 32; ++i) {
            const Vec3 c = heatColor((float(i) + 0.5f) / 32.f);
            bar->AddRectFilled(ImVec2(p.x + w * float(i) / 32.f, p.y), ImVec2(p.x + w * float(i + 1) / 32.f, p.y + h),
                               ImGui::ColorConvertFloat4ToU32(ImVec4(c.x, c.y, c.z, 1.f)));
        }
        ImGui::Dummy(ImVec2(w, h));
        ImGui::SameLine();
        if (*v.buffer == AovKind::Rays)
            ImGui::Text("0 .. %.0f rays", most);
        else
            ImGui::Text("0 .. %.0f ns (measured: differs run to run)", most);
    }
    // Glass the depth limit blacks out (app/gui/depth_hint.h: found by tracing a grid of pixels).
    hint.clear();
    if (app.depthHint && app.depthHint->depth == app.live.depth && !v.buffer) {
        hint = app.depthHint->text();
        ImGui::PushTextWrapPos(std::max(ImGui::GetContentRegionAvail().x - buttonWidth("Set depth 00") - 8.f, 100.f));
        ImGui::TextColored(ImVec4(1.f, 0.8f, 0.35f, 1.f), "%s", hint.c_str());
        ImGui::PopTextWrapPos();
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("%d of the %d sampled pixels hit glass first; traced at depth %d in %s",
                              app.depthHint->glassPixels, app.depthHint->sampled, kProbeDepth,
                              formatSeconds(app.depthHint->seconds).c_str());
        ImGui::SameLine();
        const std::string set = "Set depth " + std::to_string(app.depthHint->suggested);
        if (ImGui::SmallButton(set.c_str())) app.edit.depth = app.depthHint->suggested;
    }
    ImVec2 avail = ImGui::GetContentRegionAvail();
    if (avail.x < 4 || avail.y < 4) {
        ImGui::End();
        return;
    }
    const bool side = v.compare == CompareMode::SideBySide;
    const float gap = side ? 4.f : 0.f;
    float fit = std::min((avail.x - gap) / (float(m_width) * (side ? 2.f : 1.f)), avail.y / float(m_height));
    if (fit >= 1.f) fit = std::floor(fit);
    float scale = v.zoom > 0 ? v.zoom : std::max(fit, 1e-3f);
    ImVec2 start = ImGui::GetCursorScreenPos();
    ImVec2 origin(std::floor(start.x + (v.zoom > 0 ? v.panX : 0.f)), std::floor(start.y + (v.zoom > 0 ? v.panY : 0.f)));
    ImVec2 size(float(m_width) * scale, float(m_height) * scale);
    ImGui::InvisibleButton(
        "image", avail,
        ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight | ImGuiButtonFlags_MouseButtonMiddle);
    const bool hovered = ImGui::IsItemHovered();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->PushClipRect(start, ImVec2(start.x + avail.x, start.y + avail.y), true);
    ImTextureID res = (ImTextureID)(intptr_t)m_texture;
    ImTextureID gl = (ImTextureID)(intptr_t)glTexture;
    const bool glOk = glTexture != 0 && glWidth == m_width && glHeight == m_height;
    ImVec2 end(origin.x + size.x, origin.y + size.y);
    switch (v.compare) {
        case CompareMode::Result:
            dl->AddImage(res, origin, end);
            break;
        case CompareMode::GlView:
            if (glOk) dl->AddImage(gl, origin, end, ImVec2(0, 1), ImVec2(1, 0));
            break;
        case CompareMode::SideBySide: {
            dl->AddImage(res, origin, end);
            ImVec2 o2(origin.x + size.x + gap, origin.y);
            if (glOk) dl->AddImage(gl, o2, ImVec2(o2.x + size.x, end.y), ImVec2(0, 1), ImVec2(1, 0));
            break;
        }
        case CompareMode::Wipe: {
            if (glOk) dl->AddImage(gl, origin, end, ImVec2(0, 1), ImVec2(1, 0));
            float xw = origin.x + size.x * v.wipe;
            dl->AddImage(res, origin, ImVec2(xw, end.y), ImVec2(0, 0), ImVec2(v.wipe, 1));
            dl->AddLine(ImVec2(xw, origin.y), ImVec2(xw, end.y), IM_COL32(255, 220, 40, 255), 2.f);
            break;
        }
        case CompareMode::HeatMap:
            if (glOk && m_heatValid) dl->AddImage((ImTextureID)(intptr_t)m_heatTexture, origin, end);
            break;
    }
    if (!glOk && v.compare != CompareMode::Result)
        dl->AddText(ImVec2(start.x + 4, start.y + 4), IM_COL32(255, 200, 80, 255),
                    "GL view not available at this size");
    imageX = origin.x;
    imageY = origin.y;
    imageScale = scale;

    // The picked pixel stays marked across re-renders.
    if (app.picked && app.picked->width == m_width && app.picked->height == m_height) {
        ImVec2 a(origin.x + app.picked->x * scale, origin.y + app.picked->y * scale);
        float s = std::max(scale, 1.f);
        dl->AddRect(ImVec2(a.x - 2, a.y - 2), ImVec2(a.x + s + 2, a.y + s + 2), IM_COL32(255, 60, 200, 255));
    }

    ImGuiIO& io = ImGui::GetIO();
    float mx = io.MousePos.x - origin.x, my = io.MousePos.y - origin.y;
    if (side && mx >= size.x + gap) mx -= size.x + gap;
    int px = int(std::floor(mx / scale)), py = int(std::floor(my / scale));
    bool inside = px >= 0 && py >= 0 && px < m_width && py < m_height;
    if (hovered) {
        if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && v.compare == CompareMode::Wipe &&
            std::fabs(io.MousePos.x - (origin.x + size.x * v.wipe)) < 8.f)
            m_wipeDrag = true;
        if (ImGui::IsMouseReleased(ImGuiMouseButton_Left) && !m_wipeDrag && inside &&
            ImGui::GetMouseDragDelta(ImGuiMouseButton_Left).x == 0 &&
            ImGui::GetMouseDragDelta(ImGuiMouseButton_Left).y == 0)
            cmd.pickPixel(px, py);
        if (io.MouseWheel != 0.f) {
            // Zoom about the cursor.
            float old = scale;
            float next = std::clamp(io.MouseWheel > 0 ? old * 2.f : old / 2.f, 0.125f, 32.f);
            float ox = (v.zoom > 0 ? v.panX : origin.x - start.x), oy = (v.zoom > 0 ? v.panY : origin.y - start.y);
            float cx = io.MousePos.x - start.x, cy = io.MousePos.y - start.y;
            // Over the right image of side by side, the gap does not scale.
            const float g = side && io.MousePos.x - origin.x >= size.x + gap ? gap : 0.f;
            v.panX = cx - g - (cx - g - ox) * next / old;
            v.panY = cy - (cy - oy) * next / old;
            v.zoom = next;
        }
        if (ImGui::IsMouseClicked(ImGuiMouseButton_Right) || ImGui::IsMouseClicked(ImGuiMouseButton_Middle)) {
            if (v.zoom <= 0) {
                v.zoom = scale;
                v.panX = origin.x - start.x;
                v.panY = origin.y - start.y;
            }
            m_panDrag = true;
        }
    }
    if (m_wipeDrag) {
        v.wipe = std::clamp((io.MousePos.x - origin.x) / std::max(size.x, 1.f), 0.f, 1.f);
        if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) m_wipeDrag = false;
    }
    if (m_panDrag) {
        v.panX += io.MouseDelta.x;
        v.panY += io.MouseDelta.y;
        if (!ImGui::IsMouseDown(ImGuiMouseButton_Right) && !ImGui::IsMouseDown(ImGuiMouseButton_Middle))
            m_panDrag = false;
    }
    // Value under the cursor: what the tracer produced and the byte written,
    // or the AOV's value (its Data encoding) and the byte shown.
    hoverX = hoverY = -1;
    readout.clear();
    if (hovered && inside) {
        const AovBuffers* b = app.aov.buffers.get();
        if (m_showingAov && b && b->width == m_width && b->height == m_height && app.aov.shown.width == m_width &&
            app.aov.shown.height == m_height) {
            const RenderScene* scene = app.aov.scene.get();
            readout = "(" + std::to_string(px) + ", " + std::to_string(py) + ")  " +
                      aovValueText(*b, app.aov.shownKind, px, py, scene);
            const Vec3 c = app.aov.shown.at(px, py);
            readout += "  bytes " + std::to_string(int(toByte(c.x))) + " " + std::to_string(int(toByte(c.y))) + " " +
                       std::to_string(int(toByte(c.z)));
        } else if (!m_showingAov && app.result.width == m_width && app.result.height == m_height) {
            Vec3 c = app.result.at(px, py);
            char text[160];
            std::snprintf(text, sizeof text, "(%d, %d)  %.4f %.4f %.4f  bytes %d %d %d", px, py, c.x, c.y, c.z,
                          int(toByte(c.x)), int(toByte(c.y)), int(toByte(c.z)));
            readout = text;
        }
        if (!readout.empty()) {
            hoverX = px;
            hoverY = py;
            ImVec2 ts = ImGui::CalcTextSize(readout.c_str());
            ImVec2 at(start.x + 4, start.y + avail.y - ts.y - 6);
            dl->AddRectFilled(ImVec2(at.x - 3, at.y - 2), ImVec2(at.x + ts.x + 3, at.y + ts.y + 2),
                              IM_COL32(0, 0, 0, 180));
            dl->AddText(at, IM_COL32(255, 255, 255, 255), readout.c_str());
        }
    }
    if (v.buffer && (!app.aovCurrent() || !m_showingAov)) {
        std::string note = std::string(app.aov.computing ? "computing " : "waiting for the render: ") +
                           toString(*v.buffer) + (m_showingAov ? " (shown: before the last edit)" : "");
        dl->AddText(ImVec2(start.x + 4, start.y + 4), IM_COL32(255, 200, 80, 255), note.c_str());
    }
    dl->PopClipRect();
    ImGui::End();
}

}  // namespace specula::gui

#pragma once
/// The result view: the traced image in a GL texture, updated once a frame
/// with glTexSubImage2D for the tiles finished since the last frame only;
/// shown with zoom, pan, exposure, the value of the pixel under the cursor,
/// side-by-side or wipe comparison with the GL view, the difference heat map
/// against it (the one `specula compare-gl` writes), and image saving.
/// Clicking a pixel picks it (AppState::picked, the ray inspector's input).
///
/// GL calls happen in upload() and the destructor, on the thread that owns
/// the context; drawWindow() only issues ImGui calls.
#include <cstdint>
#include <string>
#include <vector>

#include "app/gui/app_state.h"
#include "app/gui/commands.h"
#include "glview/gl_scene_view.h"

namespace specula::gui {

/// The pixel readout's value of an AOV buffer (its Data encoding: what
/// `specula render --aov NAME --out F.exr` writes; the object id with the
/// drawable's node path when `scene` is the one it was computed for).
std::string aovValueText(const AovBuffers& b, AovKind kind, int x, int y, const RenderScene* scene);

class ResultView {
public:
    ResultView() = default;
    ~ResultView();
    ResultView(const ResultView&) = delete;
    ResultView& operator=(const ResultView&) = delete;

    /// Uploads the dirty rectangles of app.result (all of it when the size
    /// or the exposure changed) and clears app.resultDirty.
    void upload(AppState& app);
    /// In heat-map mode: rebuilds the heat map of `gl`'s image against the
    /// traced colour when either changed (`glDrew`: the GL view drew this
    /// frame). Call after upload(), on the GL thread.
    void uploadHeatMap(const AppState& app, const glview::GlSceneView& gl, bool glDrew);
    unsigned heatMapTextureId() const { return m_heatTexture; }
    /// `glTexture` / `glWidth` x `glHeight`: the GL view's texture, for comparison.
    void drawWindow(AppState& app, Commands& cmd, unsigned glTexture, int glWidth, int glHeight);

    unsigned textureId() const { return m_texture; }
    /// Tiles uploaded so far (tests: only dirty tiles are uploaded).
    uint64_t uploadedRects() const { return m_uploadedRects; }
    uint64_t uploadedPixels() const { return m_uploadedPixels; }
    /// Reads the texture back as 8-bit RGB, row 0 at the top.
    bool readTexture(std::vector<uint8_t>& rgb, int& width, int& height) const;

    /// Where the result image was drawn last frame (screen pixels), for layout checks.
    float imageX = 0, imageY = 0, imageScale = 0;
    /// The image pixel under the cursor last frame (-1: none) and the value
    /// line shown for it (empty when none).
    int hoverX = -1, hoverY = -1;
    std::string readout;
    /// The depth hint shown this frame ("" when none): app/gui/depth_hint.h.
    std::string hint;
    /// The texture holds the selected AOV buffer (not the colour).
    bool showingAov() const { return m_showingAov; }

private:
    void uploadRect(const Image& img, const TileRect& r, float gain);

    unsigned m_texture = 0;
    int m_width = 0, m_height = 0;
    float m_exposure = 0;
    bool m_showingAov = false;
    uint64_t m_aovVersion = 0;
    std::vector<uint8_t> m_staging;
    uint64_t m_uploadedRects = 0, m_uploadedPixels = 0;
    unsigned m_heatTexture = 0;
    uint64_t m_heatUploads = ~0ull;  // m_uploadedRects when the heat map was built
    bool m_heatValid = false;
    bool m_wipeDrag = false;
    bool m_panDrag = false;
};

}  // namespace specula::gui

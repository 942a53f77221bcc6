#pragma once
/// The workbench's window layout: panels tile the viewport, computed from
/// the window size, until the user moves or resizes one; a window the user
/// placed keeps its place but is kept inside the viewport (title bar and
/// body), also when the ini file put it off-screen. Which windows the user
/// placed is kept in the ini file beside ImGui's own window entries.
/// Panels report their main controls (noteControl) so tests can check they
/// are on screen.
#include <imgui.h>

struct ImGuiSettingsHandler;

#include <map>
#include <string>
#include <vector>

namespace specula::gui {

struct LayoutRect {
    float x = 0, y = 0, w = 0, h = 0;
};

/// The tile of a panel in a viewport of `display` with a menu bar `top` high.
LayoutRect tileFor(const std::string& window, ImVec2 display, float top);

class Layout {
public:
    /// Registers the ini handler; call once after ImGui::CreateContext, before the first frame.
    void install();
    /// Before a panel's Begin: places it at its tile when it has not been
    /// placed for this viewport size (and the user has not moved it).
    void before(const char* window);
    /// After every panel was drawn (before ImGui::Render): windows that moved
    /// since they were tiled become user-placed; every drawn panel is kept
    /// inside the viewport.
    void after();
    /// View > Reset layout: every panel back to its tile.
    void reset();
    bool userPlaced(const std::string& window) const;

private:
    struct Entry {
        bool user = false;
        ImVec2 tiledFor{0, 0};  // the viewport size of the last tiling
        LayoutRect tile;
    };
    std::map<std::string, Entry> m_windows;
    std::vector<std::string> m_drawn;  // this frame

    static void* readOpen(ImGuiContext*, ImGuiSettingsHandler*, const char*);
    static void readLine(ImGuiContext*, ImGuiSettingsHandler*, void*, const char*);
    static void writeAll(ImGuiContext*, ImGuiSettingsHandler*, ImGuiTextBuffer*);
};

/// A panel's main control, as drawn this frame: the last item's rectangle
/// and the part of its window it is visible in.
struct ControlRect {
    std::string window;
    ImVec2 min, max;          // the item
    ImVec2 clipMin, clipMax;  // its window's visible inner region
};
/// Records the last item as a main control of the current window (for the layout tests).
void noteControl(const char* name);
/// The controls noted since the last clearNotedControls().
const std::map<std::string, ControlRect>& notedControls();
void clearNotedControls();
/// A setting's tooltip naming its command-line flag ("--depth N"): shown
/// while the last item is hovered, and recorded with the item's rectangle
/// so the tests can check every setting has one.
void settingTip(const char* text);
/// The last item is an action (Restart, Save as preset), not a setting.
void noteAction();
struct TipRect {
    ImVec2 min, max;
    std::string text;  // empty for an action
};
/// Recorded since clearNotedControls(); the tip shown this frame ("" when none).
const std::vector<TipRect>& notedTips();
const std::string& shownTip();
/// A line of text a panel shows, under a key (for the tests; cleared with the controls).
void noteText(const std::string& key, const std::string& text);
const std::map<std::string, std::string>& notedTexts();

}  // namespace specula::gui

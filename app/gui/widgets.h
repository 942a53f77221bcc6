#pragma once
/// Small ImGui helpers shared by the panels (osg vectors in colour and drag
/// widgets, number formatting, help markers).
#include <osg/Vec3>
#include <osg/Vec4>
#include <string>

namespace specula::gui {

/// ColorEdit4 on an osg::Vec4; returns true when changed.
bool colorEdit(const char* label, osg::Vec4& c);
bool dragVec3(const char* label, osg::Vec3& v, float speed = 0.01f);
bool dragVec4(const char* label, osg::Vec4& v, float speed = 0.01f);
/// A "(?)" marker showing `text` when hovered.
void helpMarker(const char* text);
/// Item width from the space left in the window: everything but room for
/// `widestLabel` (and a "(?)" marker after it), so no label is cut at the
/// right edge. Pair with ImGui::PopItemWidth().
void pushItemWidthForLabel(const char* widestLabel, bool withHelpMarker = false);
/// SameLine() when an item `width` wide still fits on the current line;
/// otherwise the next item starts a new line.
void sameLineIfFits(float width);
/// The width of a (small) button labelled `label`.
float buttonWidth(const char* label);
/// "12.3 ms" below a second, "1.23 s" above.
std::string formatSeconds(double s);
/// "1.2M", "345k", "12".
std::string formatCount(unsigned long long n);
/// The last part of a path.
std::string baseName(const std::string& path);

}  // namespace specula::gui

#pragma once
/// osgText labels as GL draws them (docs/rendering-model.md, "Text"):
/// an osgText::Text becomes an osg::Geometry of its glyph quads, in the
/// text drawable's model coordinates, with a state set that says in
/// fixed-function terms what OSG 3.6's text shader does, so extraction
/// traces it as any other textured, blended geometry.
#include <osg/Drawable>
#include <osg/Geometry>
#include <osg/Matrixd>
#include <vector>

namespace specula {

/// The render camera, for labels that face the screen (AxisAlignment
/// SCREEN) or keep a size in pixels (CharacterSizeMode SCREEN_COORDS and
/// the capped mode): as osgText computes them in the cull traversal.
struct TextCamera {
    osg::Matrixd modelView;        // the text drawable's model to eye coordinates
    osg::Matrixd projection;       // the render camera's perspective
    double width = 1, height = 1;  // the image, in pixels (GL's viewport)
};

/// True for the osgText drawables textGeometry traces (osgText::Text and
/// classes derived from it).
bool isTracedText(const osg::Drawable& d);

/// What the traced label leaves out that GL draws, or nullptr: a backdrop
/// (shadow or outline, drawn by OSG's text shader) or a bounding-box or
/// alignment decoration.
const char* textOmission(const osg::Drawable& d);

/// One label's glyph quads: one geometry per glyph texture, in the text's
/// own coordinates, and the matrix OSG draws them with (text to model).
struct TextGeometry {
    std::vector<osg::ref_ptr<osg::Geometry>> parts;
    osg::Matrixd matrix;
};

/// The glyph quads of `d` (an osgText::Text) as GL draws them from
/// `camera`: the text's own coordinates and matrix (alignment, rotation,
/// axis alignment, screen facing and screen size), texture coordinates into
/// the font's glyph texture, the text colour (or its gradient) as vertex
/// colours, and the state OSG's text shader amounts to. No parts when the
/// label draws nothing or `d` is not a traced text.
TextGeometry textGeometry(const osg::Drawable& d, const TextCamera& camera);

}  // namespace specula

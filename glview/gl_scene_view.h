#pragma once
/// OSG's own OpenGL pipeline drawing a scene offscreen: an osgViewer in an
/// embedded window (single-threaded) whose master camera draws into a colour
/// and a depth texture through a frame buffer object, from a CameraDef.
/// One place for the GL reference image: the workbench's GL view
/// (app/gui/gl_viewport.h) builds on it, and `specula compare-gl`
/// (glview/gl_reference.h) renders with it, so both draw exactly the same way.
///
/// Must be used on the thread that owns a current GL context.
#include <osg/Group>
#include <osg/Texture2D>
#include <osgGA/TrackballManipulator>
#include <osgViewer/Viewer>
#include <vector>

#include "core/base/image.h"
#include "core/scene/scene.h"

namespace specula::glview {

class GlSceneView {
public:
    GlSceneView(int width, int height);
    virtual ~GlSceneView();
    GlSceneView(const GlSceneView&) = delete;
    GlSceneView& operator=(const GlSceneView&) = delete;

    /// Shows `root` (null: nothing) with the scene's background.
    void setSceneRoot(osg::Node* root, Vec3 background);
    /// Texture size = render resolution.
    void setSize(int width, int height);
    /// Puts the trackball at `camera` (its home position) and sets the projection.
    /// `camera` in the scene frame whose world position is `origin`.
    void setCamera(const CameraDef& camera, Vec3d origin = {});
    void setHeadlight(bool on);
    /// One frame of osgViewer with the scene posed at `simulationTime`
    /// (seconds) by the same update frames extraction uses
    /// (core/scene/animate.h), so the traced image is of the same moment.
    /// The viewer's own update traversal is kept off the scene, which it
    /// would otherwise advance by the wall clock. Leaves framebuffer 0 bound.
    void drawFrame(double simulationTime);
    /// The camera the view shows now, in the scene frame at `origin`.
    CameraDef camera(Vec3d origin = {}) const;

    unsigned textureId() const;
    int width() const { return m_width; }
    int height() const { return m_height; }
    /// Reads the colour texture (row 0 at the top) / the depth texture (1 = far, background).
    bool readColor(Image& out) const;
    bool readDepth(std::vector<float>& out) const;
    /// The colour texture as 8-bit RGB, row 0 at the top (the framebuffer's own bytes).
    bool readColorBytes(std::vector<uint8_t>& rgb) const;

    osgViewer::Viewer* viewer() { return m_viewer.get(); }

protected:
    void attachTextures();

    osg::ref_ptr<osgViewer::Viewer> m_viewer;
    osg::ref_ptr<osgViewer::GraphicsWindowEmbedded> m_window;
    osg::ref_ptr<osgGA::TrackballManipulator> m_manipulator;
    /// The viewer's scene data: the scene first, then whatever a subclass adds.
    osg::ref_ptr<osg::Group> m_root;
    osg::ref_ptr<osg::Node> m_scene;
    osg::ref_ptr<osg::Texture2D> m_color, m_depth;
    int m_width = 1, m_height = 1;
    float m_fovy = 30.f;
    /// Set by every change that needs a new frame (the workbench redraws on it).
    bool m_redraw = true;
    /// Set by setCamera(): the next frame's view change is not the user's.
    bool m_ignoreCameraChange = true;
};

}  // namespace specula::glview

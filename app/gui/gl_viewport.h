#pragma once
/// The GL view: OSG renders the scene being edited with osgViewer in a
/// window embedded in the workbench's GLFW context (glview::GlSceneView,
/// which `specula compare-gl` renders with too), its master camera drawing
/// into a colour and a depth texture; the colour texture is shown in an ImGui window. Mouse
/// events over the image go to OSG's trackball. The texture has the render
/// resolution and the camera the tracer's eye, centre, up and field of view,
/// so the GL view and the traced image line up pixel for pixel (wipe and
/// side-by-side comparison, the coverage test).
///
/// Must be used on the thread that owns the GL context, with it current.
#include <osg/Group>
#include <osg/MatrixTransform>
#include <vector>

#include "app/gui/app_state.h"
#include "app/gui/commands.h"
#include "core/base/image.h"
#include "core/inspect/inspect.h"
#include "glview/gl_scene_view.h"

namespace specula::gui {

/// The colour the GL view draws a ray of that kind in (also the Help menu's legend).
osg::Vec4 rayColour(RaySegment::Type type);
/// Segments of rays the tracer did not cast (RaySegment::cut).
osg::Vec4 cutRayColour();

class GlViewport : public glview::GlSceneView {
public:
    GlViewport(int width, int height);
    ~GlViewport() override;

    /// Shows `root` (null: nothing) with the scene's background; drops the overlays.
    void setScene(osg::Node* root, Vec3 background);
    /// Wireframe overlay on the drawables under the selection (none when empty).
    void setHighlight(const AppState& app);
    /// The ray inspector's tree drawn over the scene as coloured segments
    /// (primary white, reflection cyan, refraction violet, shadow lit yellow,
    /// shadow blocked red, normals green) with the hit points; the hovered
    /// ray (and light) drawn thick. Null: none.
    void setRays(const RayTree* tree, int hoveredRay, int hoveredLight, float sceneRadius);
    /// What setRays() built, for tests: the tree it shows and the group of
    /// its geometries (thin lines, hit points, then the hovered lines thick).
    const RayTree* raysTree() const { return m_raysTree; }
    const osg::Group* rayOverlay() const { return m_rays.get(); }
    void requestRedraw() { m_redraw = true; }
    bool pendingRedraw() const { return m_redraw; }

    /// Renders with OSG when something changed (input, scene, size, edits).
    /// Returns true when it drew. Leaves framebuffer 0 bound.
    bool render();
    /// Wall seconds the last render() spent drawing (0 before the first).
    double lastDrawSeconds() const { return m_lastDrawSeconds; }
    /// How many times render() drew.
    int framesDrawn() const { return m_framesDrawn; }
    /// After render(): the user moved the camera since the last call.
    bool takeCameraChange();

    /// The "GL View" ImGui window: the image, trackball input, Home.
    void drawWindow(AppState& app, Commands& cmd);

    /// Call after any GL work outside OSG (ImGui's renderer, texture uploads):
    /// tells OSG's state cache that the GL state is no longer what it set.
    void dirtyOsgState();

    /// Where the image was drawn in the last frame (screen pixels), for layout checks.
    float imageX = 0, imageY = 0, imageScale = 0;

    /// The simulation time the view shows the scene at (drawFrame poses it there).
    void setSimulationTime(double seconds);
    double simulationTime() const { return m_simTime; }
    /// The queue drawWindow() forwards mouse events to (window pixels, y up).
    osgGA::EventQueue* eventQueue() { return m_window->getEventQueue(); }

    /// Ctrl + left drag over the image: the selection's transform follows the
    /// mouse in the view plane (at the depth of the point grabbed), as
    /// "move transform" edits; the trackball gets none of it.
    bool movingTransform() const { return m_move.active; }

private:
    void forwardInput(AppState& app, Commands& cmd, float x0, float y0, float scale, bool hovered);
    /// The GL view's point at window pixel (x, y up) and depth z (0..1).
    osg::Vec3d unproject(double x, double y, double z) const;
    bool startMove(AppState& app, float x, float y);

    osg::ref_ptr<osg::Group> m_overlay;
    int m_framesDrawn = 0;
    bool m_cameraChanged = false;
    osg::Matrixd m_lastView;
    unsigned m_buttonsDown = 0;  // bit b: ImGui mouse button b was pressed over the image
    float m_lastMouseX = -1, m_lastMouseY = -1;
    std::vector<osg::Node*> m_highlighted;                  // the selection the overlay was built for
    const SceneGraphBinding* m_highlightedGraph = nullptr;  // and the extraction
    osg::ref_ptr<osg::MatrixTransform> m_rays;
    const RayTree* m_raysTree = nullptr;
    int m_raysHover = -2, m_raysHoverLight = -2;
    double m_simTime = 0;
    double m_lastDrawSeconds = 0;
    struct MoveDrag {
        bool active = false;
        std::vector<osg::ref_ptr<osg::Node>> path;  // root .. the transform
        osg::Matrixd startLocal;
        double depth = 0.5;  // window depth of the grabbed point
        float x0 = 0, y0 = 0, lastX = 0, lastY = 0;
    } m_move;
};

}  // namespace specula::gui

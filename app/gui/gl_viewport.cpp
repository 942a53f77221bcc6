#include "app/gui/gl_viewport.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <osg/Depth>
#include <osg/GLExtensions>
#include <osg/LineWidth>
#include <osg/Material>
#include <osg/MatrixTransform>
#include <osg/Point>
#include <osg/PolygonMode>

#include "app/gui/layout.h"
#include "app/gui/scene_edits.h"
#include "core/render/renderer.h"

namespace specula::gui {

namespace {

/// Drawables highlighted at most: a group with more shows the first ones.
constexpr size_t kMaxHighlighted = 5000;

/// Yellow wireframe, unlit, over everything: whatever state the drawable has.
osg::StateSet* makeHighlightState() {
    const unsigned force = osg::StateAttribute::ON | osg::StateAttribute::OVERRIDE | osg::StateAttribute::PROTECTED;
    const unsigned off = osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE | osg::StateAttribute::PROTECTED;
    auto* ss = new osg::StateSet;
    ss->setAttributeAndModes(new osg::PolygonMode(osg::PolygonMode::FRONT_AND_BACK, osg::PolygonMode::LINE), force);
    auto* m = new osg::Material;
    m->setColorMode(osg::Material::OFF);
    m->setAmbient(osg::Material::FRONT_AND_BACK, {0, 0, 0, 1});
    m->setDiffuse(osg::Material::FRONT_AND_BACK, {0, 0, 0, 1});
    m->setSpecular(osg::Material::FRONT_AND_BACK, {0, 0, 0, 1});
    m->setEmission(osg::Material::FRONT_AND_BACK, {1.f, 0.85f, 0.1f, 1});
    ss->setAttributeAndModes(m, force);
    ss->setMode(GL_LIGHTING, force);
    ss->setTextureMode(0, GL_TEXTURE_2D, off);
    ss->setMode(GL_BLEND, off);
    ss->setAttributeAndModes(new osg::Depth(osg::Depth::ALWAYS, 0, 1, false), force);
    ss->setAttributeAndModes(new osg::LineWidth(1.f), force);
    ss->setRenderBinDetails(1000, "RenderBin");
    return ss;
}

}  // namespace

GlViewport::GlViewport(int width, int height) : GlSceneView(width, height) {
    m_overlay = new osg::Group;
    m_overlay->setStateSet(makeHighlightState());
    m_root->addChild(m_overlay);
    m_rays = new osg::MatrixTransform;  // the tree's scene frame: translated to its origin
    m_rays->setStateSet(makeHighlightState());
    m_rays->getStateSet()->removeAttribute(osg::StateAttribute::POLYGONMODE);
    m_rays->getStateSet()->removeAttribute(osg::StateAttribute::MATERIAL);
    m_rays->getStateSet()->setMode(
        GL_LIGHTING, osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE | osg::StateAttribute::PROTECTED);
    m_root->addChild(m_rays);
}

GlViewport::~GlViewport() {
    // The overlays go first; GlSceneView's destructor then releases the GL
    // objects while the context is still current.
    m_overlay->removeChildren(0, m_overlay->getNumChildren());
    m_rays->removeChildren(0, m_rays->getNumChildren());
}

osg::Vec4 rayColour(RaySegment::Type t) {
    switch (t) {
        case RaySegment::Type::Primary:
            return osg::Vec4(1, 1, 1, 1);
        case RaySegment::Type::Reflection:
            return osg::Vec4(0.2f, 0.9f, 1, 1);
        case RaySegment::Type::Refraction:
            return osg::Vec4(0.75f, 0.4f, 1, 1);
        case RaySegment::Type::ShadowLit:
            return osg::Vec4(1, 0.9f, 0.2f, 1);
        case RaySegment::Type::ShadowBlocked:
            return osg::Vec4(1, 0.25f, 0.2f, 1);
        case RaySegment::Type::Normal:
            return osg::Vec4(0.3f, 1, 0.3f, 1);
    }
    return osg::Vec4(1, 1, 1, 1);
}

osg::Vec4 cutRayColour() {
    return osg::Vec4(0.55f, 0.55f, 0.55f, 1);
}

void GlViewport::setScene(osg::Node* root, Vec3 background) {
    m_overlay->removeChildren(0, m_overlay->getNumChildren());
    m_highlighted.clear();
    m_rays->removeChildren(0, m_rays->getNumChildren());
    m_raysTree = nullptr;
    setSceneRoot(root, background);
}

void GlViewport::setHighlight(const AppState& app) {
    std::vector<osg::Node*> sel;
    for (const auto& n : app.selection.path) sel.push_back(n.get());
    // Rebuilt after every extraction too: a moved transform moves the drawables' world matrices.
    if (sel == m_highlighted && app.graph.get() == m_highlightedGraph) return;
    m_highlighted = sel;
    m_highlightedGraph = app.graph.get();
    m_overlay->removeChildren(0, m_overlay->getNumChildren());
    m_redraw = true;
    if (sel.empty() || !app.graph) return;
    const osg::Node* target = sel.back();
    size_t count = 0;
    for (const DrawableLink& d : app.graph->drawables) {
        if (std::find(d.nodePath.begin(), d.nodePath.end(), target) == d.nodePath.end()) continue;
        // The drawable itself under a transform to its world matrix: the
        // overlay shares its geometry (billboards show unturned).
        auto* xf = new osg::MatrixTransform(osg::computeLocalToWorld(d.nodePath));
        xf->addChild(d.drawable.get());
        m_overlay->addChild(xf);
        if (++count >= kMaxHighlighted) break;
    }
}

void GlViewport::setRays(const RayTree* tree, int hoveredRay, int hoveredLight, float sceneRadius) {
    if (tree == m_raysTree && hoveredRay == m_raysHover && hoveredLight == m_raysHoverLight) return;
    m_raysTree = tree;
    m_raysHover = hoveredRay;
    m_raysHoverLight = hoveredLight;
    m_rays->removeChildren(0, m_rays->getNumChildren());
    m_redraw = true;
    if (!tree || tree->nodes.empty()) return;
    m_rays->setMatrix(osg::Matrixd::translate(tree->origin.x, tree->origin.y, tree->origin.z));
    const float r = sceneRadius > 0 ? sceneRadius : 1.f;
    std::vector<RaySegment> segs = raySegments(*tree, 0.5f * r, 0.05f * r);
    auto colorOf = [](const RaySegment& s) { return s.cut ? cutRayColour() : rayColour(s.type); };
    // Two geometries: every segment thin, the hovered ones thick on top.
    for (int pass = 0; pass < 2; ++pass) {
        osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
        osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
        osg::ref_ptr<osg::Vec3Array> pts = new osg::Vec3Array;
        for (const RaySegment& sg : segs) {
            bool hovered = sg.ray == hoveredRay &&
                           (hoveredLight < 0 || sg.light == hoveredLight || sg.type == RaySegment::Type::Primary ||
                            sg.type == RaySegment::Type::Reflection || sg.type == RaySegment::Type::Refraction);
            if (pass == 1 && !hovered) continue;
            v->push_back({sg.from.x, sg.from.y, sg.from.z});
            v->push_back({sg.to.x, sg.to.y, sg.to.z});
            c->push_back(colorOf(sg));
            c->push_back(colorOf(sg));
            bool ray = sg.type == RaySegment::Type::Primary || sg.type == RaySegment::Type::Reflection ||
                       sg.type == RaySegment::Type::Refraction;
            if (pass == 0 && ray && !sg.miss && !sg.cut) pts->push_back({sg.to.x, sg.to.y, sg.to.z});
        }
        if (v->empty()) continue;
        osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
        g->setUseDisplayList(false);
        g->setVertexArray(v.get());
        g->setColorArray(c.get(), osg::Array::BIND_PER_VERTEX);
        g->addPrimitiveSet(new osg::DrawArrays(GL_LINES, 0, GLsizei(v->size())));
        g->getOrCreateStateSet()->setAttribute(
            new osg::LineWidth(pass == 0 ? 1.5f : 4.f),
            osg::StateAttribute::ON | osg::StateAttribute::OVERRIDE | osg::StateAttribute::PROTECTED);
        m_rays->addChild(g);
        if (!pts->empty()) {
            osg::ref_ptr<osg::Geometry> p = new osg::Geometry;
            p->setUseDisplayList(false);
            p->setVertexArray(pts.get());
            osg::ref_ptr<osg::Vec4Array> pc = new osg::Vec4Array;
            pc->push_back({1, 0.4f, 0.9f, 1});
            p->setColorArray(pc.get(), osg::Array::BIND_OVERALL);
            p->addPrimitiveSet(new osg::DrawArrays(GL_POINTS, 0, GLsizei(pts->size())));
            p->getOrCreateStateSet()->setAttribute(new osg::Point(6.f), osg::StateAttribute::ON);
            m_rays->addChild(p);
        }
    }
}

bool GlViewport::render() {
    if (!m_redraw) return false;
    m_redraw = false;
    const double t0 = nowSeconds();
    drawFrame(m_simTime);
    m_lastDrawSeconds = nowSeconds() - t0;
    ++m_framesDrawn;
    osg::Matrixd view = m_viewer->getCamera()->getViewMatrix();
    if (m_ignoreCameraChange) {
        m_ignoreCameraChange = false;
    } else if (view != m_lastView) {
        m_cameraChanged = true;
    }
    m_lastView = view;
    // The first frames create the FBO and texture objects; draw once more
    // so the image is complete before it is shown.
    if (m_framesDrawn < 2) m_redraw = true;
    return true;
}

void GlViewport::setSimulationTime(double seconds) {
    if (seconds == m_simTime) return;
    m_simTime = seconds;
    m_redraw = true;
}

bool GlViewport::takeCameraChange() {
    bool c = m_cameraChanged;
    m_cameraChanged = false;
    return c;
}

void GlViewport::dirtyOsgState() {
    osg::State* state = m_window->getState();
    // Not dirtyAllModes() or reset(): called every frame, those make OSG's lighting vanish.
    state->dirtyAllAttributes();
    state->dirtyAllVertexArrays();
}

osg::Vec3d GlViewport::unproject(double x, double y, double z) const {
    const osg::Camera* cam = m_viewer->getCamera();
    const osg::Matrixd vpw =
        cam->getViewMatrix() * cam->getProjectionMatrix() * cam->getViewport()->computeWindowMatrix();
    return osg::Vec3d(x, y, z) * osg::Matrixd::inverse(vpw);
}

bool GlViewport::startMove(AppState& app, float x, float y) {
    if (app.selection.empty()) return false;
    osg::NodePath path;
    osg::Transform* t = specula::nearestEditableTransform(app.selection.nodePath(), &path);
    if (!t) return false;
    // The depth of the pixel grabbed; over the background, the transform's bound centre's.
    double z = 1;
    std::vector<float> depth;
    const int col = std::min(std::max(int(x), 0), m_width - 1),
              row = std::min(std::max(int(float(m_height) - y), 0), m_height - 1);
    if (readDepth(depth) && !depth.empty()) z = depth[size_t(row) * size_t(m_width) + size_t(col)];
    if (!(z < 1)) {
        const osg::Camera* cam = m_viewer->getCamera();
        const osg::Vec3d c =
            t->getBound().center() * osg::computeLocalToWorld(osg::NodePath(path.begin(), path.end() - 1));
        z = (c * cam->getViewMatrix() * cam->getProjectionMatrix() * cam->getViewport()->computeWindowMatrix()).z();
        if (!(z > 0 && z < 1)) z = 0.5;
    }
    m_move = MoveDrag{};
    m_move.active = true;
    for (osg::Node* n : path) m_move.path.push_back(n);
    m_move.startLocal = specula::localMatrix(*t);
    m_move.depth = z;
    m_move.x0 = m_move.lastX = x;
    m_move.y0 = m_move.lastY = y;
    return true;
}

void GlViewport::forwardInput(AppState& app, Commands& cmd, float x0, float y0, float scale, bool hovered) {
    ImGuiIO& io = ImGui::GetIO();
    osgGA::EventQueue* q = m_window->getEventQueue();
    float x = (io.MousePos.x - x0) / scale;
    float y = float(m_height) - (io.MousePos.y - y0) / scale;  // OSG: y up
    if (m_move.active) {
        if (!ImGui::IsMouseDown(0)) {
            m_move = MoveDrag{};
        } else if (x != m_move.lastX || y != m_move.lastY) {
            m_move.lastX = x;
            m_move.lastY = y;
            const osg::Vec3d d = unproject(x, y, m_move.depth) - unproject(m_move.x0, m_move.y0, m_move.depth);
            osg::NodePath path;
            for (const auto& n : m_move.path) path.push_back(n.get());
            cmd.editTransform(path.back(), specula::translatedInWorld(path, m_move.startLocal, d), "move transform");
        }
        return;  // the trackball sees none of the drag
    }
    if (hovered && io.KeyCtrl && ImGui::IsMouseClicked(0) && startMove(app, x, y)) return;
    bool any = false;
    if ((hovered || m_buttonsDown) && (x != m_lastMouseX || y != m_lastMouseY)) {
        q->mouseMotion(x, y);
        m_lastMouseX = x;
        m_lastMouseY = y;
        any = m_buttonsDown != 0;
    }
    static const int kOsgButton[3] = {1, 3, 2};  // ImGui left, right, middle -> OSG 1, 3, 2
    for (int b = 0; b < 3; ++b) {
        if (hovered && ImGui::IsMouseClicked(b)) {
            q->mouseButtonPress(x, y, kOsgButton[b]);
            m_buttonsDown |= 1u << b;
            any = true;
        }
        if ((m_buttonsDown & (1u << b)) && !ImGui::IsMouseDown(b)) {
            q->mouseButtonRelease(x, y, kOsgButton[b]);
            m_buttonsDown &= ~(1u << b);
            any = true;
        }
    }
    if (hovered && io.MouseWheel != 0.f) {
        q->mouseScroll(io.MouseWheel > 0 ? osgGA::GUIEventAdapter::SCROLL_UP : osgGA::GUIEventAdapter::SCROLL_DOWN);
        any = true;
    }
    if (any) m_redraw = true;
}

void GlViewport::drawWindow(AppState& app, Commands& cmd) {
    if (!ImGui::Begin("GL View", &app.panels.glView)) {
        ImGui::End();
        return;
    }
    if (ImGui::SmallButton("Home")) cmd.resetCamera();
    ImGui::SameLine();
    if (ImGui::SmallButton(app.view.playing ? "Pause" : "Play")) app.view.playing = !app.view.playing;
    noteAction();
    noteControl("Play / Pause");
    ImGui::SameLine();
    float t = float(app.edit.time);
    app.view.timeRange = std::max(app.view.timeRange, t);
    ImGui::SetNextItemWidth(std::max(80.f, std::min(240.f, ImGui::GetContentRegionAvail().x * 0.3f)));
    if (ImGui::SliderFloat("##time", &t, 0.f, app.view.timeRange, "t = %.2f s")) {
        app.edit.time = std::max(0.f, t);
        app.view.playing = false;
    }
    settingTip("--time SECONDS: the simulation time OSG's update traversal poses the scene at (the trace follows)");
    ImGui::SameLine();
    ImGui::TextDisabled("%dx%d  left: rotate  middle: pan  right/wheel: zoom  Ctrl+left: move transform%s", m_width,
                        m_height, app.userCamera ? "  (the trace follows this camera)" : "");
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "Ctrl + left drag over the image moves the selected transform (or the nearest MatrixTransform or "
            "PositionAttitudeTransform above the selected node) in the view plane, at the depth of the point "
            "grabbed; the trace follows. One drag is one undo step (Ctrl+Z).");
    if (!app.hasScene()) {
        ImGui::TextDisabled("No scene loaded");
        ImGui::End();
        return;
    }
    ImVec2 avail = ImGui::GetContentRegionAvail();
    float scale = std::min(avail.x / float(m_width), avail.y / float(m_height));
    if (scale >= 1.f) scale = std::floor(scale);  // whole pixels when it fits: exact comparison
    if (scale <= 0.f) scale = 1e-3f;
    ImVec2 size(float(m_width) * scale, float(m_height) * scale);
    ImVec2 p = ImGui::GetCursorScreenPos();
    p.x = std::floor(p.x);
    p.y = std::floor(p.y);
    ImGui::SetCursorScreenPos(p);
    // An invisible button takes the mouse, so drags turn the trackball
    // instead of moving the window.
    ImGui::InvisibleButton(
        "view", size,
        ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight | ImGuiButtonFlags_MouseButtonMiddle);
    bool hovered = ImGui::IsItemHovered();
    if (unsigned id = textureId())
        ImGui::GetWindowDrawList()->AddImage((ImTextureID)(intptr_t)id, p, ImVec2(p.x + size.x, p.y + size.y),
                                             ImVec2(0, 1), ImVec2(1, 0));
    imageX = p.x;
    imageY = p.y;
    imageScale = scale;
    forwardInput(app, cmd, p.x, p.y, scale, hovered);
    ImGui::End();
}

}  // namespace specula::gui

#include "glview/gl_scene_view.h"

#include <algorithm>
#include <osg/GLExtensions>
#include <osgUtil/UpdateVisitor>

#include "core/scene/animate.h"

namespace specula::glview {

namespace {

osg::Vec3d toOsg(Vec3 v) {
    return {v.x, v.y, v.z};
}
Vec3 fromOsg(const osg::Vec3d& v) {
    return {float(v.x()), float(v.y()), float(v.z())};
}

}  // namespace

GlSceneView::GlSceneView(int width, int height) : m_width(std::max(width, 1)), m_height(std::max(height, 1)) {
    m_viewer = new osgViewer::Viewer;
    m_viewer->setThreadingModel(osgViewer::ViewerBase::SingleThreaded);
    m_window = m_viewer->setUpViewerAsEmbeddedInWindow(0, 0, m_width, m_height);
    m_viewer->setKeyEventSetsDone(0);
    m_viewer->setQuitEventSetsDone(false);
    // The GL view must show every pixel the tracer traces: no culling of
    // small features (the tracer has none).
    osg::Camera* cam = m_viewer->getCamera();
    cam->setCullingMode(cam->getCullingMode() & ~osg::CullSettings::SMALL_FEATURE_CULLING);
    cam->setProjectionResizePolicy(osg::Camera::FIXED);
    cam->setRenderTargetImplementation(osg::Camera::FRAME_BUFFER_OBJECT);
    m_window->getEventQueue()->getCurrentEventState()->setMouseYOrientation(
        osgGA::GUIEventAdapter::Y_INCREASING_UPWARDS);
    m_manipulator = new osgGA::TrackballManipulator;
    m_manipulator->setAllowThrow(false);  // no animation: the view is redrawn only on change
    m_viewer->setCameraManipulator(m_manipulator.get(), false);
    m_root = new osg::Group;
    m_viewer->setSceneData(m_root.get());
    // osg::View's NO_LIGHT (the headlight off) also takes GL_LIGHTING out of
    // the viewer's defaults, so a scene with lights of its own that never
    // enables lighting would draw unlit; the headlight switch means the
    // headlight only, in both views (docs/rendering-model.md, "The headlight").
    m_root->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::ON);
    // drawFrame() poses the scene; the viewer's update visitor stops at the
    // root, so the camera manipulator still updates.
    osg::ref_ptr<osgUtil::UpdateVisitor> update = new osgUtil::UpdateVisitor;
    update->setTraversalMode(osg::NodeVisitor::TRAVERSE_NONE);
    m_viewer->setUpdateVisitor(update.get());
    attachTextures();
    setCamera(CameraDef{});
}

GlSceneView::~GlSceneView() {
    // The GL context is still current here (its owner destroys the view
    // before the window): let OSG delete its GL objects now.
    m_viewer->setSceneData(nullptr);
    m_viewer->releaseGLObjects(m_window->getState());
}

void GlSceneView::attachTextures() {
    osg::Camera* cam = m_viewer->getCamera();
    cam->detach(osg::Camera::COLOR_BUFFER);
    cam->detach(osg::Camera::DEPTH_BUFFER);
    m_color = new osg::Texture2D;
    m_color->setTextureSize(m_width, m_height);
    m_color->setInternalFormat(GL_RGBA8);
    m_color->setSourceFormat(GL_RGBA);
    m_color->setSourceType(GL_UNSIGNED_BYTE);
    m_color->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
    m_color->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
    m_color->setResizeNonPowerOfTwoHint(false);
    m_depth = new osg::Texture2D;
    m_depth->setTextureSize(m_width, m_height);
    m_depth->setInternalFormat(GL_DEPTH_COMPONENT24);
    m_depth->setSourceFormat(GL_DEPTH_COMPONENT);
    m_depth->setSourceType(GL_FLOAT);
    m_depth->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
    m_depth->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
    m_depth->setResizeNonPowerOfTwoHint(false);
    cam->attach(osg::Camera::COLOR_BUFFER, m_color.get());
    cam->attach(osg::Camera::DEPTH_BUFFER, m_depth.get());
    cam->dirtyAttachmentMap();
    m_window->resized(0, 0, m_width, m_height);
    m_window->getEventQueue()->windowResize(0, 0, m_width, m_height);
    cam->setViewport(0, 0, m_width, m_height);
    m_redraw = true;
}

void GlSceneView::setSceneRoot(osg::Node* root, Vec3 background) {
    if (m_scene) m_root->removeChild(m_scene.get());
    m_scene = root;
    if (root) m_root->insertChild(0, root);
    m_viewer->getCamera()->setClearColor(osg::Vec4(background.x, background.y, background.z, 1.f));
    m_redraw = true;
}

void GlSceneView::setSize(int width, int height) {
    width = std::max(width, 1);
    height = std::max(height, 1);
    if (width == m_width && height == m_height) return;
    m_width = width;
    m_height = height;
    attachTextures();
    m_viewer->getCamera()->setProjectionMatrixAsPerspective(m_fovy, double(m_width) / m_height, 0.1, 1000.0);
}

void GlSceneView::setCamera(const CameraDef& c, Vec3d origin) {
    m_fovy = c.fovyDeg;
    // OSG's perspective: gluPerspective(fovy, width/height); near and far
    // are recomputed each frame from the bounds, which moves no pixel.
    m_viewer->getCamera()->setProjectionMatrixAsPerspective(m_fovy, double(m_width) / m_height, 0.1, 1000.0);
    const osg::Vec3d o(origin.x, origin.y, origin.z);
    m_manipulator->setHomePosition(toOsg(c.eye) + o, toOsg(c.center) + o, toOsg(c.up));
    m_manipulator->home(0.0);
    m_ignoreCameraChange = true;
    m_redraw = true;
}

void GlSceneView::setHeadlight(bool on) {
    auto mode = on ? osg::View::HEADLIGHT : osg::View::NO_LIGHT;
    if (m_viewer->getLightingMode() == mode) return;
    m_viewer->setLightingMode(mode);
    m_redraw = true;
}

void GlSceneView::drawFrame(double simulationTime) {
    if (m_scene) poseSceneAtTime(m_scene.get(), simulationTime);
    m_viewer->frame(simulationTime);
    osg::State* state = m_window->getState();
    osg::GLExtensions* ext = state->get<osg::GLExtensions>();
    if (ext && ext->glBindFramebuffer) ext->glBindFramebuffer(GL_FRAMEBUFFER_EXT, 0);
    // Hand the context back with GL's default client-array state. OSG leaves
    // the last geometry's arrays enabled and its client texture unit active;
    // the next osg::State on this context (another view, a compare-gl pass)
    // assumes the defaults, never disables them, and Mesa then reads a stale
    // texture-coordinate array with another geometry's indices, past its end.
    if (state->getCurrentVertexArrayState()) {
        state->disableAllVertexArrays();
        state->unbindVertexBufferObject();
        state->unbindElementBufferObject();
    }
    state->setClientActiveTextureUnit(0);
    state->setActiveTextureUnit(0);
}

CameraDef GlSceneView::camera(Vec3d origin) const {
    osg::Vec3d eye, center, up;
    m_manipulator->getTransformation(eye, center, up);
    const osg::Vec3d o(origin.x, origin.y, origin.z);
    CameraDef c;
    c.eye = fromOsg(eye - o);
    c.center = fromOsg(center - o);
    c.up = fromOsg(up);
    c.fovyDeg = m_fovy;
    return c;
}

unsigned GlSceneView::textureId() const {
    osg::Texture::TextureObject* to = m_color->getTextureObject(m_window->getState()->getContextID());
    return to ? to->id() : 0;
}

bool GlSceneView::readColorBytes(std::vector<uint8_t>& rgb) const {
    unsigned id = textureId();
    if (!id) return false;
    std::vector<uint8_t> buf(size_t(m_width) * size_t(m_height) * 4);
    glBindTexture(GL_TEXTURE_2D, id);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_UNSIGNED_BYTE, buf.data());
    glBindTexture(GL_TEXTURE_2D, 0);
    rgb.resize(size_t(m_width) * size_t(m_height) * 3);
    for (int y = 0; y < m_height; ++y)
        for (int x = 0; x < m_width; ++x) {
            const uint8_t* p = &buf[(size_t(m_height - 1 - y) * size_t(m_width) + size_t(x)) * 4];
            uint8_t* q = &rgb[(size_t(y) * size_t(m_width) + size_t(x)) * 3];
            q[0] = p[0];
            q[1] = p[1];
            q[2] = p[2];
        }
    return true;
}

bool GlSceneView::readColor(Image& out) const {
    std::vector<uint8_t> rgb;
    if (!readColorBytes(rgb)) return false;
    out = Image(m_width, m_height);
    for (size_t i = 0; i < out.pixels.size(); ++i)
        out.pixels[i] = Vec3(rgb[3 * i] / 255.f, rgb[3 * i + 1] / 255.f, rgb[3 * i + 2] / 255.f);
    return true;
}

bool GlSceneView::readDepth(std::vector<float>& out) const {
    osg::Texture::TextureObject* to = m_depth->getTextureObject(m_window->getState()->getContextID());
    if (!to) return false;
    std::vector<float> buf(size_t(m_width) * size_t(m_height));
    glBindTexture(GL_TEXTURE_2D, to->id());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTexImage(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT, GL_FLOAT, buf.data());
    glBindTexture(GL_TEXTURE_2D, 0);
    out.resize(buf.size());
    for (int y = 0; y < m_height; ++y)
        std::copy(&buf[size_t(m_height - 1 - y) * size_t(m_width)], &buf[size_t(m_height - y) * size_t(m_width)],
                  &out[size_t(y) * size_t(m_width)]);
    return true;
}

}  // namespace specula::glview

#include "core/scene/extract.h"

#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <osg/Billboard>
#include <osg/BlendFunc>
#include <osg/Camera>
#include <osg/ClearNode>
#include <osg/Geometry>
#include <osg/LOD>
#include <osg/LightModel>
#include <osg/LightSource>
#include <osg/LineWidth>
#include <osg/Material>
#include <osg/NodeVisitor>
#include <osg/Point>
#include <osg/TexEnv>
#include <osg/Texture2D>
#include <osg/TriangleIndexFunctor>
#include <set>
#include <sstream>
#include <tuple>

#include "core/base/error.h"
#include "core/base/thread_pool.h"
#include "core/scene/animate.h"
#include "core/scene/extract_raster.h"
#include "core/scene/extract_text.h"
#include "core/scene/extract_units.h"
#include "core/scene/gl_triangles.h"
#include "core/scene/graph_checks.h"
#include "core/scene/graph_counts.h"
#include "core/scene/home_camera.h"
#include "core/scene/instancing.h"
#include "core/scene/not_traced.h"
#include "core/scene/photorealism.h"
#include "core/scene/state_inherit.h"
#include "core/texture/texture_convert.h"

#ifndef GL_RESCALE_NORMAL
#define GL_RESCALE_NORMAL 0x803A  // GL 1.2
#endif

namespace specula {

namespace {

constexpr int kMaxLights = 8;

/// Runs fn(i) for every i in [0, n) on `pool`, or on the caller without one.
/// Each task runs in the caller's floating-point mode (the pool's workers
/// flush denormals; extraction computes exactly what the caller would).
/// Tasks keep the errors of their input for the caller to raise in walk
/// order; anything else a task throws (out of memory) is rethrown here, the
/// lowest index's, once every task has finished.
void runTasks(ThreadPool* pool, size_t n, const std::function<void(size_t)>& fn) {
    if (!pool || n < 2) {
        for (size_t i = 0; i < n; ++i) fn(i);
        return;
    }
    const unsigned csr = _mm_getcsr();
    std::vector<std::exception_ptr> failed(n);
    pool->parallelFor(n, [&](size_t i, int) {
        const unsigned own = _mm_getcsr();
        _mm_setcsr(csr);
        try {
            fn(i);
        } catch (...) {
            failed[i] = std::current_exception();
        }
        _mm_setcsr(own);
    });
    for (const std::exception_ptr& e : failed)
        if (e) std::rethrow_exception(e);
}

/// Extraction's pool, made the first time a batch of tasks is worth it:
/// waking workers costs more than a small scene's whole extraction, so
/// batches under ExtractOptions::minParallelWork elements (vertices,
/// indices) run on the caller, as do all with one thread.
class LazyPool {
public:
    LazyPool(int threads, size_t minWork) : m_threads(threads), m_minWork(minWork) {}
    ThreadPool* forWork(size_t work) {
        if (m_threads < 2 || work < m_minWork) return nullptr;
        if (!m_pool) m_pool = std::make_unique<ThreadPool>(m_threads);
        return m_pool.get();
    }

private:
    int m_threads;
    size_t m_minWork;
    std::unique_ptr<ThreadPool> m_pool;
};

using Slot = StateSlot;  // core/scene/state_inherit.h

/// The state in effect at a node, as osg::State would compute it.
struct StateFrame {
    Slot material, lightModel, texture, texEnv;
    Slot lighting, texture2D;
    Slot normalize, rescaleNormal;  // GL_NORMALIZE, GL_RESCALE_NORMAL (Material::normals)
    Slot light[kMaxLights];
    PhotorealismFlags flags;
    TexUnitsFrame units;
    // Fragment state (core/scene/extract_raster.h).
    Slot blendFunc, blendEquation, blendColor, alphaFunc, cullFace, frontFace, shadeModel, fog;
    Slot blend, alphaTest, culling, fogOn;
    Slot point, lineWidth, pointSmooth, lineSmooth;   // points and lines
    std::shared_ptr<const NotTracedState> notTraced;  // what GL draws and the tracer does not (not_traced.h)
};

void applyStateSet(StateFrame& f, const osg::StateSet* ss) {
    if (!ss) return;
    applyAttribute(f.material, ss->getAttributePair(osg::StateAttribute::MATERIAL));
    applyAttribute(f.lightModel, ss->getAttributePair(osg::StateAttribute::LIGHTMODEL));
    applyAttribute(f.texture, ss->getTextureAttributePair(0, osg::StateAttribute::TEXTURE));
    applyAttribute(f.texEnv, ss->getTextureAttributePair(0, osg::StateAttribute::TEXENV));
    applyAttribute(f.blendFunc, ss->getAttributePair(osg::StateAttribute::BLENDFUNC));
    applyAttribute(f.blendEquation, ss->getAttributePair(osg::StateAttribute::BLENDEQUATION));
    applyAttribute(f.blendColor, ss->getAttributePair(osg::StateAttribute::BLENDCOLOR));
    applyAttribute(f.alphaFunc, ss->getAttributePair(osg::StateAttribute::ALPHAFUNC));
    applyAttribute(f.cullFace, ss->getAttributePair(osg::StateAttribute::CULLFACE));
    applyAttribute(f.frontFace, ss->getAttributePair(osg::StateAttribute::FRONTFACE));
    applyAttribute(f.shadeModel, ss->getAttributePair(osg::StateAttribute::SHADEMODEL));
    applyAttribute(f.fog, ss->getAttributePair(osg::StateAttribute::FOG));
    applyAttribute(f.point, ss->getAttributePair(osg::StateAttribute::POINT));
    applyAttribute(f.lineWidth, ss->getAttributePair(osg::StateAttribute::LINEWIDTH));
    for (const auto& [mode, value] : ss->getModeList()) {
        if (mode == GL_BLEND)
            applyMode(f.blend, value);
        else if (mode == GL_ALPHA_TEST)
            applyMode(f.alphaTest, value);
        else if (mode == GL_CULL_FACE)
            applyMode(f.culling, value);
        else if (mode == GL_FOG)
            applyMode(f.fogOn, value);
        else if (mode == GL_LIGHTING)
            applyMode(f.lighting, value);
        else if (mode == GL_NORMALIZE)
            applyMode(f.normalize, value);
        else if (mode == GL_RESCALE_NORMAL)
            applyMode(f.rescaleNormal, value);
        else if (mode == GL_POINT_SMOOTH)
            applyMode(f.pointSmooth, value);
        else if (mode == GL_LINE_SMOOTH)
            applyMode(f.lineSmooth, value);
        else if (mode >= GL_LIGHT0 && mode < GL_LIGHT0 + kMaxLights)
            applyMode(f.light[mode - GL_LIGHT0], value);
    }
    const auto& tml = ss->getTextureModeList();
    if (!tml.empty())
        for (const auto& [mode, value] : tml[0])
            if (mode == GL_TEXTURE_2D) applyMode(f.texture2D, value);
    applyTexUnits(f.units, ss);
}

Vec4 toVec4(const osg::Vec4& v) {
    return {v.x(), v.y(), v.z(), v.w()};
}

/// Reads element i of any vertex-like OSG array as a Vec4 (w = 1 for 3-vectors).
bool readArray4(const osg::Array* a, unsigned i, Vec4& out, float defaultW = 1.f) {
    if (!a || i >= a->getNumElements()) return false;
    switch (a->getType()) {
        case osg::Array::Vec2ArrayType: {
            auto& v = (*static_cast<const osg::Vec2Array*>(a))[i];
            out = {v.x(), v.y(), 0.f, defaultW};
            return true;
        }
        case osg::Array::Vec3ArrayType: {
            auto& v = (*static_cast<const osg::Vec3Array*>(a))[i];
            out = {v.x(), v.y(), v.z(), defaultW};
            return true;
        }
        case osg::Array::Vec4ArrayType: {
            auto& v = (*static_cast<const osg::Vec4Array*>(a))[i];
            out = {v.x(), v.y(), v.z(), v.w()};
            return true;
        }
        case osg::Array::Vec2dArrayType: {
            auto& v = (*static_cast<const osg::Vec2dArray*>(a))[i];
            out = {float(v.x()), float(v.y()), 0.f, defaultW};
            return true;
        }
        case osg::Array::Vec3dArrayType: {
            auto& v = (*static_cast<const osg::Vec3dArray*>(a))[i];
            out = {float(v.x()), float(v.y()), float(v.z()), defaultW};
            return true;
        }
        case osg::Array::Vec4dArrayType: {
            auto& v = (*static_cast<const osg::Vec4dArray*>(a))[i];
            out = {float(v.x()), float(v.y()), float(v.z()), float(v.w())};
            return true;
        }
        case osg::Array::Vec4ubArrayType: {
            auto& v = (*static_cast<const osg::Vec4ubArray*>(a))[i];
            out = {v.r() / 255.f, v.g() / 255.f, v.b() / 255.f, v.a() / 255.f};
            return true;
        }
        case osg::Array::Vec3ubArrayType: {
            auto& v = (*static_cast<const osg::Vec3ubArray*>(a))[i];
            out = {v.x() / 255.f, v.y() / 255.f, v.z() / 255.f, 1.f};
            return true;
        }
        default:
            return false;
    }
}

/// Reads the protected member as the int it is stored as.
struct LightSourceFrame : osg::LightSource {
    static bool relative(const osg::LightSource& ls) {
        int v = 0;
        static_assert(sizeof(v) == sizeof(ReferenceFrame), "enum stored as int");
        std::memcpy(&v, &(ls.*(&LightSourceFrame::_referenceFrame)), sizeof v);
        return v == int(RELATIVE_RF);
    }
};

/// A vertex position of any supported vertex array, in double (double
/// arrays keep their digits; homogeneous w divided out).
osg::Vec3d readPosition(const osg::Array* a, unsigned i) {
    switch (a->getType()) {
        case osg::Array::Vec2dArrayType: {
            auto& v = (*static_cast<const osg::Vec2dArray*>(a))[i];
            return {v.x(), v.y(), 0.0};
        }
        case osg::Array::Vec3dArrayType:
            return (*static_cast<const osg::Vec3dArray*>(a))[i];
        case osg::Array::Vec4dArrayType: {
            auto& v = (*static_cast<const osg::Vec4dArray*>(a))[i];
            osg::Vec3d p(v.x(), v.y(), v.z());
            return v.w() != 0.0 && v.w() != 1.0 ? p / v.w() : p;
        }
        default: {
            Vec4 v;
            readArray4(a, i, v);
            osg::Vec3d p(v.x, v.y, v.z);
            return a->getDataSize() == 4 && v.w != 0.f && v.w != 1.f ? p / double(v.w) : p;
        }
    }
}

bool isSupportedVertexArray(const osg::Array* a) {
    if (!a) return false;
    switch (a->getType()) {
        case osg::Array::Vec2ArrayType:
        case osg::Array::Vec3ArrayType:
        case osg::Array::Vec4ArrayType:
        case osg::Array::Vec2dArrayType:
        case osg::Array::Vec3dArrayType:
        case osg::Array::Vec4dArrayType:
            return true;
        default:
            return false;
    }
}

/// Collects the triangles of one primitive set as index triples.
struct TriangleCollector {
    std::vector<std::array<unsigned, 3>>* out = nullptr;
    void operator()(unsigned a, unsigned b, unsigned c) { out->push_back({a, b, c}); }
};

/// Collects the points and line segments of one primitive set (the modes
/// osg::TriangleIndexFunctor passes over) and notes modes nothing traces.
struct WideCollector : osg::PrimitiveIndexFunctor {
    std::vector<unsigned> points;
    std::vector<std::array<unsigned, 2>> segments;
    bool otherMode = false;  // adjacency or patches

    void setVertexArray(unsigned, const osg::Vec2*) override {}
    void setVertexArray(unsigned, const osg::Vec3*) override {}
    void setVertexArray(unsigned, const osg::Vec4*) override {}
    void setVertexArray(unsigned, const osg::Vec2d*) override {}
    void setVertexArray(unsigned, const osg::Vec3d*) override {}
    void setVertexArray(unsigned, const osg::Vec4d*) override {}
    void drawArrays(GLenum mode, GLint first, GLsizei count) override {
        m_idx.clear();
        for (GLsizei i = 0; i < count; ++i) m_idx.push_back(unsigned(first + i));
        flush(mode);
    }
    template <typename T>
    void elements(GLenum mode, GLsizei count, const T* indices) {
        m_idx.assign(indices, indices + (count > 0 ? count : 0));
        flush(mode);
    }
    void drawElements(GLenum mode, GLsizei count, const GLubyte* i) override { elements(mode, count, i); }
    void drawElements(GLenum mode, GLsizei count, const GLushort* i) override { elements(mode, count, i); }
    void drawElements(GLenum mode, GLsizei count, const GLuint* i) override { elements(mode, count, i); }

private:
    void flush(GLenum mode) {
        const size_t n = m_idx.size();
        switch (mode) {
            case GL_POINTS:
                points.insert(points.end(), m_idx.begin(), m_idx.end());
                break;
            case GL_LINES:
                for (size_t i = 0; i + 1 < n; i += 2) segments.push_back({m_idx[i], m_idx[i + 1]});
                break;
            case GL_LINE_STRIP:
            case GL_LINE_LOOP:
                for (size_t i = 0; i + 1 < n; ++i) segments.push_back({m_idx[i], m_idx[i + 1]});
                if (mode == GL_LINE_LOOP && n > 2) segments.push_back({m_idx[n - 1], m_idx[0]});
                break;
            default:
                if (mode > GL_POLYGON) otherMode = true;  // triangle modes go through TriangleIndexFunctor
        }
    }
    std::vector<unsigned> m_idx;
};

/// GL's rasterised width or size from a LineWidth or Point value: a value
/// GL refuses (not > 0, NaN) leaves the default 1; non-smooth widths are
/// rounded to whole pixels (at least 1); 255 is the largest width Mesa
/// rasterises.
float glPixelWidth(float w, bool smooth) {
    if (!(w > 0.f)) w = 1.f;
    w = std::fmin(w, 255.f);
    return smooth ? w : std::fmax(1.f, std::round(w));
}

ColorMode toColorMode(osg::Material::ColorMode m) {
    switch (m) {
        case osg::Material::AMBIENT:
            return ColorMode::Ambient;
        case osg::Material::DIFFUSE:
            return ColorMode::Diffuse;
        case osg::Material::SPECULAR:
            return ColorMode::Specular;
        case osg::Material::EMISSION:
            return ColorMode::Emission;
        case osg::Material::AMBIENT_AND_DIFFUSE:
            return ColorMode::AmbientAndDiffuse;
        default:
            return ColorMode::Off;
    }
}

/// GL's current colour for geometry without colours: osg::Material::apply
/// sets it (glColor) to the front component its ColorMode names, the diffuse
/// one when the mode is OFF (docs/rendering-model.md, section 1).
Vec4 currentColorAfter(const osg::Material& m) {
    switch (m.getColorMode()) {
        case osg::Material::AMBIENT:
            return toVec4(m.getAmbient(osg::Material::FRONT));
        case osg::Material::SPECULAR:
            return toVec4(m.getSpecular(osg::Material::FRONT));
        case osg::Material::EMISSION:
            return toVec4(m.getEmission(osg::Material::FRONT));
        default:
            return toVec4(m.getDiffuse(osg::Material::FRONT));
    }
}

MaterialSide readSide(const osg::Material& m, osg::Material::Face face) {
    MaterialSide s;
    s.emission = toVec4(m.getEmission(face));
    s.ambient = toVec4(m.getAmbient(face));
    s.diffuse = toVec4(m.getDiffuse(face));
    s.specular = toVec4(m.getSpecular(face));
    s.shininess = m.getShininess(face);
    return s;
}

class ExtractVisitor : public osg::NodeVisitor {
public:
    ExtractVisitor(RenderScene& scene, SceneGraphBinding& graph, const ExtractOptions& opt,
                   std::vector<std::string>& warnings, const osg::Matrixd& view)
        : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN),
          m_scene(scene),
          m_graph(graph),
          m_opt(opt),
          m_warnings(warnings),
          m_view(view),
          m_inverseView(osg::Matrixd::inverse(view)) {
        cameraBasis(scene.camera, m_forward, m_right, m_up);
        m_pixelSpread =
            2.f * std::tan(scene.camera.fovyDeg * 3.14159265358979f / 360.f) / float(std::max(1, opt.height));
        // The viewer's global defaults (osg::StateSet::setGlobalDefaults and
        // osgUtil::SceneView::setDefaults): a Material with colour mode
        // AMBIENT_AND_DIFFUSE, a LightModel with ambient 0.1, GL_LIGHTING on,
        // GL_LIGHT0 on for the headlight, TexEnv MODULATE.
        m_defaultMaterial = new osg::Material;
        m_defaultMaterial->setColorMode(osg::Material::AMBIENT_AND_DIFFUSE);
        m_defaultLightModel = new osg::LightModel;
        m_defaultLightModel->setAmbientIntensity(osg::Vec4(0.1f, 0.1f, 0.1f, 1.f));
        StateFrame root;
        root.material = {m_defaultMaterial.get(), false, 0, true};
        root.lightModel = {m_defaultLightModel.get(), false, 0, true};
        root.lighting = {nullptr, true, 0, true};
        root.normalize = {nullptr, false, 0, true};  // GL's defaults; the viewer sets neither
        root.rescaleNormal = {nullptr, false, 0, true};
        root.light[0] = {nullptr, opt.headlight, 0, true};
        root.texture2D = {nullptr, false, 0, true};
        // setGlobalDefaults also sets a BlendFunc (SRC_ALPHA, ONE_MINUS_SRC_ALPHA)
        // with GL_BLEND off: what GL_BLEND on without a BlendFunc blends with
        // (osgText labels, whose state set turns blending on and sets none).
        m_defaultBlendFunc = new osg::BlendFunc;
        root.blendFunc = {m_defaultBlendFunc.get(), false, 0, true};
        root.notTraced = NotTracedState::viewerDefaults(opt.headlight);
        m_stack.push_back(root);
        m_frames.push_back(nullptr);
    }

    void apply(osg::Node& node) override {
        ++m_scene.nodeCount;
        noteNotTracedNode(m_scene.notTraced, node, getNodePath());
        pushState(node);
        osg::Group* fx = std::strcmp(node.libraryName(), "osgFX") == 0 ? node.asGroup() : nullptr;
        auto* lod = dynamic_cast<osg::LOD*>(&node);
        if (fx) {
            // An osgFX effect traverses nothing until a GL context has
            // validated one of its techniques: its children as a plain group.
            for (unsigned i = 0; i < fx->getNumChildren(); ++i) fx->getChild(i)->accept(*this);
        } else if (lod && lod->getRangeMode() == osg::LOD::PIXEL_SIZE_ON_SCREEN) {
            // The children whose range holds the size the cull visitor measures
            // (below), as osg::LOD::traverse picks them; an LOD by distance
            // traverses itself (getDistanceToViewPoint).
            const float required = pixelSizeOnScreen(lod->getBound());
            const unsigned n = std::min(lod->getNumChildren(), unsigned(lod->getRangeList().size()));
            for (unsigned i = 0; i < n; ++i)
                if (lod->getMinRange(i) <= required && required < lod->getMaxRange(i)) lod->getChild(i)->accept(*this);
        } else {
            traverse(node);
        }
        popFrame();
    }

    void apply(osg::ClearNode& node) override {
        if (node.getRequiresClear()) {
            osg::Vec4 c = node.getClearColor();
            m_scene.background = {c.r(), c.g(), c.b()};
        }
        apply(static_cast<osg::Node&>(node));
    }

    void apply(osg::Camera& cam) override {
        // Nested cameras that render elsewhere (render-to-texture, HUDs in
        // absolute frames) are not part of the 3D view the tracer reproduces.
        bool nestedInView = cam.getReferenceFrame() == osg::Transform::RELATIVE_RF &&
                            cam.getRenderOrder() == osg::Camera::NESTED_RENDER;
        if (!nestedInView && getNodePath().size() > 1) {
            noteNotTraced(m_scene.notTraced, "camera-outside-view", getNodePath());
            m_warnings.push_back(nodePathString(getNodePath()) + ": skipped a camera that renders outside the view");
            return;
        }
        apply(static_cast<osg::Node&>(cam));
    }

    void apply(osg::LightSource& ls) override {
        if (const osg::Light* light = ls.getLight()) addLight(ls, *light);
        apply(static_cast<osg::Node&>(ls));
    }

    void apply(osg::Drawable& drawable) override {
        ++m_scene.nodeCount;
        noteNotTracedNode(m_scene.notTraced, drawable, getNodePath());
        pushState(drawable);
        if (drawable.asGeometry() || isTracedText(drawable))
            noteNotTracedState(m_scene.notTraced, m_notTracedWalk, *m_stack.back().notTraced, drawable, getNodePath());
        if (osg::Geometry* g = drawable.asGeometry()) {
            osg::Matrixd m = osg::computeLocalToWorld(getNodePath());
            if (m_opt.instancing && instanceCandidate(*g, m)) {
                if (g->containsDeprecatedData()) g->fixDeprecatedData();
                queue(*g, m, getNodePath(), true);
            } else {
                addGeometry(*g, m, getNodePath());
            }
        } else if (isTracedText(drawable)) {
            addText(drawable);
        }
        popFrame();
    }

    void apply(osg::Billboard& bb) override {
        ++m_scene.nodeCount;
        pushState(bb);
        osg::Matrixd localToWorld = osg::computeLocalToWorld(getNodePath());
        osg::Matrixd worldToLocal = osg::Matrixd::inverse(localToWorld);
        osg::Vec3d eyeWorld = osg::Vec3d(0, 0, 0) * m_inverseView;
        osg::Vec3 eyeLocal = eyeWorld * worldToLocal;
        for (unsigned i = 0; i < bb.getNumDrawables(); ++i) {
            osg::Drawable* d = bb.getDrawable(i);
            osg::Geometry* g = d ? d->asGeometry() : nullptr;
            if (d) {
                osg::NodePath dp = getNodePath();
                dp.push_back(d);
                noteNotTracedNode(m_scene.notTraced, *d, dp);
            }
            if (!g) {
                if (d && isTracedText(*d)) {
                    osg::NodePath dp = getNodePath();
                    dp.push_back(d);
                    noteNotTraced(m_scene.notTraced, "osgtext", dp);
                }
                continue;
            }
            // As the cull visitor does: the billboard's matrix premultiplies
            // the model-view; back to world space through the inverse view.
            osg::Matrix modelView = localToWorld * m_view;
            bb.computeMatrix(modelView, eyeLocal, bb.getPosition(i));
            osg::Matrixd world = osg::Matrixd(modelView) * m_inverseView;
            osg::NodePath path = getNodePath();
            path.push_back(d);
            ++m_scene.nodeCount;
            pushState(*d);
            noteNotTracedState(m_scene.notTraced, m_notTracedWalk, *m_stack.back().notTraced, *d, path);
            addGeometry(*g, world, path);
            popFrame();
        }
        popFrame();
    }

    bool sawLight0() const { return m_sawLight0; }

    /// A bound's size on screen as the cull visitor measures it for an LOD
    /// (osg::CullingSet::clampedPixelSize at LOD scale 1, the viewer's): its
    /// radius over its centre's dot with the pixel-size vector that
    /// CullingSet::computePixelSizeVector makes from the viewport (the
    /// render's size), the projection (the camera's fovy at that aspect) and
    /// the modelview at the node.
    float pixelSizeOnScreen(const osg::BoundingSphere& bs) const {
        const double w = std::max(1, m_opt.width), h = std::max(1, m_opt.height);
        const osg::Matrixd P = osg::Matrixd::perspective(m_scene.camera.fovyDeg, w / h, 1.0, 1e4);
        const osg::Matrixd M = osg::computeLocalToWorld(getNodePath()) * m_view;
        const double p00 = P(0, 0) * w * 0.5, p20x = P(2, 0) * w * 0.5 + P(2, 3) * w * 0.5;
        const osg::Vec3d sx(M(0, 0) * p00 + M(0, 2) * p20x, M(1, 0) * p00 + M(1, 2) * p20x,
                            M(2, 0) * p00 + M(2, 2) * p20x);
        const double p11 = P(1, 1) * h * 0.5, p21y = P(2, 1) * h * 0.5 + P(2, 3) * h * 0.5;
        const osg::Vec3d sy(M(0, 1) * p11 + M(0, 2) * p21y, M(1, 1) * p11 + M(1, 2) * p21y,
                            M(2, 1) * p11 + M(2, 2) * p21y);
        const double ratio = 0.7071067811 / std::sqrt(sx.length2() + sy.length2());
        const osg::Vec4d v(M(0, 2) * P(2, 3) * ratio, M(1, 2) * P(2, 3) * ratio, M(2, 2) * P(2, 3) * ratio,
                           (M(3, 2) * P(2, 3) + M(3, 3) * P(3, 3)) * ratio);
        const osg::Vec3d c = bs.center();
        return float(std::fabs(bs.radius() / (c.x() * v.x() + c.y() * v.y() + c.z() * v.z() + v.w())));
    }

    /// An LOD's distance, as the cull visitor measures it (osg::CullStack,
    /// LOD scale 1): from the camera's eye in the LOD's own coordinates, so
    /// the tracer draws the level the GL view draws.
    float getDistanceToViewPoint(const osg::Vec3& pos, bool) const override {
        const osg::Matrixd toLocal = osg::computeWorldToLocal(getNodePath());
        const osg::Vec3d eyeLocal = (osg::Vec3d(0, 0, 0) * m_inverseView) * toLocal;
        return float((osg::Vec3d(pos) - eyeLocal).length());
    }

    /// An osgText label's glyph quads (core/scene/extract_text.h) from the
    /// render camera, each glyph texture's part under its own state. Labels
    /// cast no shadow unless the scene says so: GL draws none.
    void addText(osg::Drawable& d) {
        const osg::Matrixd localToWorld = osg::computeLocalToWorld(getNodePath());
        TextCamera cam;
        cam.modelView = localToWorld * m_view;
        cam.width = std::max(1, m_opt.width);
        cam.height = std::max(1, m_opt.height);
        cam.projection = osg::Matrixd::perspective(m_scene.camera.fovyDeg, cam.width / cam.height, 1.0, 1e4);
        TextGeometry text = textGeometry(d, cam);
        for (auto& part : text.parts) {
            pushState(*part);
            if (!m_stack.back().flags.castShadow) {
                m_stack.back().flags.castShadow = false;
                m_frames.back().reset();  // no longer the frame pushState shared
            }
            addGeometry(*part, text.matrix * localToWorld, getNodePath());
            popFrame();
        }
    }

    /// Appends the points and segments after every triangle (WidePrimitive).
    void appendWide() {
        for (const auto& w : m_wide) {
            DrawableRecord& rec = m_scene.drawables[w.source.drawable];
            if (rec.wideCount == 0) rec.firstWide = uint32_t(m_scene.triangles.size());
            ++rec.wideCount;
            m_scene.triangles.push_back(w.indices);
            m_scene.triangleMaterial.push_back(w.material);
            m_scene.triangleSource.push_back(w.source);
            m_scene.widePrims.push_back(w.prim);
            if (m_scene.materials[w.material].flat) {
                // GL_FLAT: a segment's provoking vertex is its second, a point's its own.
                const size_t tri = m_scene.triangles.size() - 1;
                m_scene.flatNormals.resize(tri + 1, Vec3(0.f));
                m_scene.flatColors.resize(tri + 1, Vec4{1, 1, 1, 1});
                m_scene.flatCorners.resize(tri + 1, 2);
                m_scene.flatNormals[tri] = m_scene.normals[w.indices[1]];
                m_scene.flatColors[tri] = m_scene.colors[w.indices[1]];
                m_scene.flatCorners[tri] = 1;
            }
        }
        m_wide.clear();
    }

private:
    void pushState(osg::Node& node) {
        StateFrame f = m_stack.back();
        applyStateSet(f, node.getStateSet());
        f.notTraced = inheritNotTraced(f.notTraced, node, m_notTracedWalk);
        PhotorealismFlags own = readPhotorealismFlags(node, where(getNodePath()), &m_warnings);
        // Nothing of its own: the parent's frame, shared by the items queued under both.
        const bool same = !node.getStateSet() && own.empty();
        own.inheritFrom(f.flags);
        f.flags = own;
        m_stack.push_back(f);
        m_frames.push_back(same ? m_frames.back() : nullptr);
    }

    void popFrame() {
        m_stack.pop_back();
        m_frames.pop_back();
    }

    /// The current frame, copied once for every item queued under it.
    std::shared_ptr<const StateFrame> sharedFrame() {
        if (!m_frames.back()) m_frames.back() = std::make_shared<const StateFrame>(m_stack.back());
        return m_frames.back();
    }

    std::string where(const osg::NodePath& path) const { return m_scene.sourceFile + ": " + nodePathString(path); }

    void addLight(const osg::LightSource& ls, const osg::Light& gl) {
        Light l;
        l.name = nodePathString(getNodePath());
        l.lightNum = gl.getLightNum();
        if (l.lightNum < 0 || l.lightNum >= kMaxLights) {
            m_warnings.push_back(l.name + ": light number " + std::to_string(l.lightNum) + " ignored (GL has 0-7)");
            return;
        }
        // RELATIVE_RF lights follow their node path; ABSOLUTE_RF lights are
        // given in eye coordinates (the cull visitor applies no model matrix).
        osg::Matrixd m = lightSourceIsRelative(ls) ? osg::computeLocalToWorld(getNodePath()) : m_inverseView;
        osg::Vec4d p = osg::Vec4d(gl.getPosition()) * m;
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()) || !std::isfinite(p.w()))
            throw Error(where(getNodePath()) + ": light position is not finite");
        if (p.w() == 0.0) {
            l.directional = true;
            l.direction = normalize(Vec3(float(p.x()), float(p.y()), float(p.z())));
            if (length(l.direction) == 0.f) {
                m_warnings.push_back(l.name + ": directional light with zero direction ignored");
                return;
            }
        } else {
            l.position = m_scene.toScene({p.x() / p.w(), p.y() / p.w(), p.z() / p.w()});
        }
        osg::Vec3d sd = osg::Matrixd::transform3x3(osg::Vec3d(gl.getDirection()), m);
        l.spotDirection = normalize(Vec3(float(sd.x()), float(sd.y()), float(sd.z())));
        l.spotExponent = gl.getSpotExponent();
        l.spotCutoff = gl.getSpotCutoff();
        if (l.spotCutoff != 180.f) l.spotCutoff = std::fmin(std::fmax(l.spotCutoff, 0.f), 90.f);
        l.cosSpotCutoff = std::cos(l.spotCutoff * 3.14159265358979f / 180.f);
        l.constantAttenuation = gl.getConstantAttenuation();
        l.linearAttenuation = gl.getLinearAttenuation();
        l.quadraticAttenuation = gl.getQuadraticAttenuation();
        l.ambient = toVec4(gl.getAmbient());
        l.diffuse = toVec4(gl.getDiffuse());
        l.specular = toVec4(gl.getSpecular());
        if (l.lightNum == 0) m_sawLight0 = true;
        for (auto& existing : m_scene.lights) {
            if (existing.lightNum == l.lightNum) {
                m_warnings.push_back(l.name + ": light number " + std::to_string(l.lightNum) +
                                     " is used twice; the later LightSource wins, as in GL");
                existing = l;
                return;
            }
        }
        m_scene.lights.push_back(l);
    }

    int textureFor(const StateFrame& f, const std::string& at) {
        if (!f.texture2D.on || !f.texture.attr) return -1;
        auto* tex = dynamic_cast<const osg::Texture2D*>(f.texture.attr);
        if (!tex || !tex->getImage()) return -1;
        auto it = m_textureIds.find(tex);
        if (it != m_textureIds.end()) return it->second;
        // Images shared by several Texture2D objects share their pixels.
        int id = int(m_scene.textures.size());
        m_scene.textures.push_back(convertTexture(*tex, at, m_opt.maxTextureTexels, m_scene.textures));
        m_textureIds[tex] = id;
        return id;
    }

    /// `uncoloured`: the geometry has no colours. Under the viewer's global
    /// Material (none in the graph) GL then lights it with its initial
    /// material, no colour tracking (docs/rendering-model.md, section 1).
    uint32_t materialFor(const StateFrame& f, const std::string& at, bool uncoloured = false) {
        const auto* own = dynamic_cast<const osg::Material*>(f.material.attr);
        const bool defaultUncoloured = uncoloured && (!own || own == m_defaultMaterial.get());
        // More than one plain 2D unit: the units' own path (extract_units.h).
        const bool units = m_units.needsUnits(f.units);
        int unitsId = -1;
        if (units) unitsId = m_unitKeys.emplace(m_units.key(f.units), int(m_unitKeys.size())).first->second;
        int tex = units ? -1 : textureFor(f, at);
        Material raster;
        readRasterState(
            {f.blendFunc.attr, f.blendEquation.attr, f.blendColor.attr, f.alphaFunc.attr, f.cullFace.attr,
             f.frontFace.attr, f.shadeModel.attr, f.fog.attr, f.blend.on, f.alphaTest.on, f.culling.on, f.fogOn.on},
            raster);
        const PhotorealismFlags& fl = f.flags;
        uint32_t mask = 0;
        for (int i = 0; i < kMaxLights; ++i)
            if (f.light[i].on) mask |= 1u << i;
        auto key = std::make_tuple(
            f.material.attr, f.lightModel.attr, tex, f.texEnv.attr, f.lighting.on, mask,
            fl.reflectiveColor ? std::make_tuple(fl.reflectiveColor->x, fl.reflectiveColor->y, fl.reflectiveColor->z)
                               : std::make_tuple(0.f, 0.f, 0.f),
            fl.castShadow.value_or(true), fl.refractiveIndex.value_or(0.f),
            fl.transmissiveColor
                ? std::make_tuple(fl.transmissiveColor->x, fl.transmissiveColor->y, fl.transmissiveColor->z)
                : std::make_tuple(0.f, 0.f, 0.f),
            unitsId, defaultUncoloured, rasterKey(raster), f.normalize.on, f.rescaleNormal.on);
        auto it = m_materialIds.find(key);
        if (it != m_materialIds.end()) return it->second;

        Material m = raster;
        auto* mat = dynamic_cast<const osg::Material*>(f.material.attr);
        if (!mat) mat = m_defaultMaterial.get();
        m.front = readSide(*mat, osg::Material::FRONT);
        m.back = readSide(*mat, osg::Material::BACK);
        m.colorMode = defaultUncoloured ? ColorMode::Off : toColorMode(mat->getColorMode());
        auto* lm = dynamic_cast<const osg::LightModel*>(f.lightModel.attr);
        if (!lm) lm = m_defaultLightModel.get();
        m.globalAmbient = toVec4(lm->getAmbientIntensity());
        m.twoSided = lm->getTwoSided();
        m.separateSpecular = lm->getColorControl() == osg::LightModel::SEPARATE_SPECULAR_COLOR;
        m.localViewer = lm->getLocalViewer();
        m.lighting = f.lighting.on;
        m.lightMask = mask;
        m.normals = f.normalize.on       ? NormalSizing::Normalized
                    : f.rescaleNormal.on ? NormalSizing::Rescaled
                                         : NormalSizing::Transformed;
        if (fl.reflectiveColor) m.reflective = *fl.reflectiveColor;
        m.castShadow = fl.castShadow.value_or(true);
        m.refractiveIndex = fl.refractiveIndex.value_or(0.f);
        if (fl.transmissiveColor)
            m.transmissive = *fl.transmissiveColor;
        else if (m.refractiveIndex > 0.f)
            m.transmissive = Vec3(1.f);  // clear glass unless tinted
        m.texture = tex;
        if (auto* te = dynamic_cast<const osg::TexEnv*>(f.texEnv.attr)) {
            m.texEnv = toTexEnvMode(te->getMode());
            m.texEnvColor = toVec4(te->getColor());
        }
        if (units) m_units.build(f.units, m, at);
        uint32_t id = uint32_t(m_scene.materials.size());
        m_scene.materials.push_back(m);
        m_materialIds[key] = id;
        return id;
    }

    struct PendingWide {
        std::array<uint32_t, 3> indices;
        uint32_t material = 0;
        TriangleSource source;
        WidePrimitive prim;
    };

    /// One geometry on one node path, as the walk met it. Flattened items are
    /// finished after the walk (finishItems) in three steps: the work that
    /// needs no material on the thread pool (prepareFlat), materials and
    /// places in walk order on the caller, then the scene's arrays filled in
    /// place on the pool (emitFlat). Instance items go through addInstance
    /// in walk order. Errors and messages stay with their item, so the
    /// scene, the first error and the warnings are those of one serial walk.
    struct Item {
        bool instance = false;  // try addInstance first (instanceCandidate said yes)
        bool flat = false;      // flattened: prepareFlat ran
        osg::ref_ptr<osg::Geometry> g;
        osg::Matrixd toWorld;
        osg::NodePath path;
        std::shared_ptr<const StateFrame> st;
        size_t warnAt = 0, notTracedAt = 0;  // where its messages go among the walk's
        // prepareFlat
        std::exception_ptr error;
        std::vector<std::string> warnings;
        std::vector<NotTraced> notTraced;
        bool empty = true;  // nothing to trace: no drawable record
        std::string at;
        DrawableRecord rec;
        std::vector<std::vector<std::array<unsigned, 3>>> sets;
        std::vector<WideCollector> wide;
        size_t total = 0, totalWide = 0;
        std::vector<Vec3> world, smooth;
        osg::Matrixd normalMatrix;  // used transposed
        bool fileNormals = false, perSet = false;
        bool scaledNormals = false;  // emitFlat stored a normal GL lights at a length other than 1
        osg::Array::Binding nb = osg::Array::BIND_OFF, cb = osg::Array::BIND_OFF;
        Vec4 current;
        uint32_t vertexCount = 0;
        // finishItems
        uint32_t material = 0, drawableId = 0, firstVertex = 0;
        // emitFlat
        std::vector<PendingWide> wideOut;
        std::vector<unsigned> emitted;  // each emitted vertex's index in g, for materials with units
    };

    void queue(osg::Geometry& g, const osg::Matrixd& toWorld, const osg::NodePath& path, bool instance) {
        Item it;
        it.instance = instance;
        it.flat = !instance;
        it.g = &g;
        it.toWorld = toWorld;
        it.path = path;
        it.st = sharedFrame();
        it.warnAt = m_warnings.size();
        it.notTracedAt = m_scene.notTraced.size();
        m_items.push_back(std::move(it));
    }

    void addGeometry(osg::Geometry& g, const osg::Matrixd& toWorld, const osg::NodePath& path) {
        // A change to the graph: made here, before any task reads it.
        if (g.containsDeprecatedData()) g.fixDeprecatedData();
        queue(g, toWorld, path, false);
    }

    /// Steps 1-3 of flattening one item (triangles, world positions, normals),
    /// everything that needs neither a material nor a place in the scene.
    /// Reads the graph only; safe on any thread.
    void prepareFlat(Item& it) const {
        try {
            prepareFlatSteps(it);
        } catch (...) {
            it.error = std::current_exception();
        }
    }

    void prepareFlatSteps(Item& it) const {
        osg::Geometry& g = *it.g;
        const osg::Matrixd& toWorld = it.toWorld;
        const osg::NodePath& path = it.path;
        const osg::Array* verts = g.getVertexArray();
        if (!verts || verts->getNumElements() == 0 || g.getNumPrimitiveSets() == 0) return;
        const std::string at = where(path);
        if (!isSupportedVertexArray(verts))
            throw Error(at + ": vertex array of type " + verts->className() + " is not supported");
        const unsigned nv = verts->getNumElements();

        // 1. Triangles of every primitive set, indices checked.
        auto& sets = it.sets;
        auto& wide = it.wide;
        sets.resize(g.getNumPrimitiveSets());
        wide.resize(g.getNumPrimitiveSets());
        size_t total = 0, totalWide = 0;
        auto checkIndex = [&](unsigned s, unsigned idx) {
            if (idx < nv) return;
            std::ostringstream msg;
            msg << at << ": primitive set " << s << " uses vertex index " << idx << " but the vertex array has " << nv
                << " vertices";
            throw Error(msg.str());
        };
        for (unsigned s = 0; s < g.getNumPrimitiveSets(); ++s) {
            const osg::PrimitiveSet* ps = g.getPrimitiveSet(s);
            if (!ps) continue;
            GlTriangleIndexFunctor<TriangleCollector> f;
            f.out = &sets[s];
            sets[s].reserve(ps->getNumIndices());  // at most; untouched pages cost nothing
            ps->accept(f);
            for (const auto& t : sets[s])
                for (unsigned idx : t) checkIndex(s, idx);
            total += sets[s].size();
            // Points and lines (docs/rendering-model.md, "Points and lines").
            ps->accept(wide[s]);
            for (unsigned idx : wide[s].points) checkIndex(s, idx);
            for (const auto& seg : wide[s].segments)
                for (unsigned idx : seg) checkIndex(s, idx);
            totalWide += wide[s].points.size() + wide[s].segments.size();
            if (wide[s].otherMode) noteNotTraced(it.notTraced, "primitive-mode", path);
        }
        it.total = total;
        it.totalWide = totalWide;
        if (total == 0 && totalWide == 0) return;

        // 2. World-space positions of the geometry's vertices.
        std::vector<Vec3>& world = it.world;
        world.resize(nv);
        for (unsigned i = 0; i < nv; ++i) {
            osg::Vec3d w = readPosition(verts, i) * toWorld;
            world[i] = m_scene.toScene({w.x(), w.y(), w.z()});
        }
        auto checkFinite = [&](unsigned idx) {
            if (!isFinite(world[idx])) {
                std::ostringstream msg;
                // The file's own values: one NaN spreads to every world coordinate.
                Vec4 raw;
                readArray4(verts, idx, raw);
                msg << at << ": vertex " << idx << " is not finite (" << raw.x << ", " << raw.y << ", " << raw.z
                    << (isFinite(raw.xyz()) ? ") after its node path's transforms" : ")");
                throw Error(msg.str());
            }
        };
        for (const auto& set : sets)
            for (const auto& t : set)
                for (unsigned idx : t) checkFinite(idx);
        for (const auto& w : wide) {
            for (unsigned idx : w.points) checkFinite(idx);
            for (const auto& seg : w.segments)
                for (unsigned idx : seg) checkFinite(idx);
        }

        // 3. Normals: from the file with their binding, else smoothed here.
        const osg::Array* normalArray = g.getNormalArray();
        osg::Array::Binding nb = normalArray ? normalArray->getBinding() : osg::Array::BIND_OFF;
        if (nb == osg::Array::BIND_UNDEFINED) nb = osg::Array::BIND_PER_VERTEX;
        bool fileNormals = normalArray && nb != osg::Array::BIND_OFF && normalArray->getNumElements() > 0;
        if (fileNormals && nb == osg::Array::BIND_PER_VERTEX && normalArray->getNumElements() < nv) {
            it.warnings.push_back(at + ": normal array shorter than the vertex array; normals computed instead");
            fileNormals = false;
        }
        it.normalMatrix = osg::Matrixd::inverse(toWorld);
        if (!fileNormals) {
            // Area-weighted average of the face normals of every triangle that
            // shares the vertex index (vertices duplicated in the file keep
            // their hard edge, as SmoothingVisitor's per-index mode does).
            it.smooth.assign(nv, Vec3(0.f));
            for (const auto& set : sets)
                for (const auto& t : set) {
                    Vec3 fn = cross(world[t[1]] - world[t[0]], world[t[2]] - world[t[0]]);
                    for (unsigned idx : t) it.smooth[idx] += fn;
                }
            for (auto& n : it.smooth) n = normalize(n);
        }
        it.fileNormals = fileNormals;
        it.nb = nb;

        const osg::Array* colorArray = g.getColorArray();
        osg::Array::Binding cb = colorArray ? colorArray->getBinding() : osg::Array::BIND_OFF;
        if (cb == osg::Array::BIND_UNDEFINED) cb = osg::Array::BIND_PER_VERTEX;
        if (colorArray && colorArray->getNumElements() == 0) cb = osg::Array::BIND_OFF;
        it.cb = cb;
        auto* stMat = dynamic_cast<const osg::Material*>(it.st->material.attr);
        it.current = currentColorAfter(stMat ? *stMat : *m_defaultMaterial);
        // PER_PRIMITIVE_SET bindings give each set its own copies of the vertices.
        it.perSet = nb == osg::Array::BIND_PER_PRIMITIVE_SET || cb == osg::Array::BIND_PER_PRIMITIVE_SET;
        it.at = at;
        uint32_t count = 0;
        emissionOrder(
            it, [&](uint32_t, unsigned, unsigned, bool) { ++count; },
            [](unsigned, size_t, const std::array<uint32_t, 3>&) {}, [](unsigned, unsigned, uint32_t) {},
            [](unsigned, const std::array<unsigned, 2>&, uint32_t, uint32_t) {});
        it.vertexCount = count;
        it.empty = false;
    }

    /// The order in which flattening emits an item's vertices and records:
    /// a vertex when a triangle first uses it (again per primitive set under
    /// PER_PRIMITIVE_SET bindings), then the points' and segments' vertices
    /// afresh. Calls vertex(local index, index in g, set, wide), then
    /// triangle(set, ordinal, local indices), point(set, index in g, local),
    /// segment(set, indices in g, local a, local b).
    template <typename OnVertex, typename OnTriangle, typename OnPoint, typename OnSegment>
    static void emissionOrder(const Item& it, OnVertex&& vertex, OnTriangle&& triangle, OnPoint&& point,
                              OnSegment&& segment) {
        std::vector<uint32_t> remap(it.world.size(), ~0u);
        uint32_t next = 0;
        auto vertexOf = [&](unsigned idx, unsigned s, bool isWide) {
            if (remap[idx] != ~0u) return remap[idx];
            remap[idx] = next;
            vertex(next, idx, s, isWide);
            return next++;
        };
        size_t ordinal = 0;
        for (unsigned s = 0; s < it.sets.size(); ++s) {
            if (it.perSet) std::fill(remap.begin(), remap.end(), ~0u);
            for (const auto& t : it.sets[s]) {
                std::array<uint32_t, 3> out;
                for (int k = 0; k < 3; ++k) out[k] = vertexOf(t[k], s, false);
                triangle(s, ordinal++, out);
            }
        }
        if (it.totalWide == 0) return;
        std::fill(remap.begin(), remap.end(), ~0u);
        for (unsigned s = 0; s < it.wide.size(); ++s) {
            if (it.perSet) std::fill(remap.begin(), remap.end(), ~0u);
            for (unsigned idx : it.wide[s].points) point(s, idx, vertexOf(idx, s, true));
            for (const auto& seg : it.wide[s].segments) {
                const uint32_t a = vertexOf(seg[0], s, true), b = vertexOf(seg[1], s, true);
                segment(s, seg, a, b);
            }
        }
    }

    /// Step 4: writes the item's vertices and triangles at the places
    /// finishItems gave it (the arrays are sized), and its points and
    /// segments (queued for appendWide). Each item writes only its own
    /// ranges; safe on any thread.
    void emitFlat(Item& it) {
        const osg::Geometry& g = *it.g;
        const osg::Array* normalArray = g.getNormalArray();
        const osg::Array* colorArray = g.getColorArray();
        const osg::Array* uvArray = g.getTexCoordArray(0);
        const Material& mat = m_scene.materials[it.material];
        const osg::Array::Binding nb = it.nb, cb = it.cb;
        // The unit world normal, times the length GL lights it with where that is
        // not 1 (docs/rendering-model.md, "Normal lengths"): the eye-space normal's
        // (the view is rigid: the world normal's) with GL_NORMALIZE and
        // GL_RESCALE_NORMAL off, the file's own under GL_RESCALE_NORMAL.
        auto glNormal = [&](const Vec4& n, bool& scaled) {
            osg::Vec3d w = osg::Matrixd::transform3x3(it.normalMatrix, osg::Vec3d(n.x, n.y, n.z));
            const Vec3 unit = normalize(Vec3(float(w.x()), float(w.y()), float(w.z())));
            return atGlLength(unit, w.x(), w.y(), w.z(), n.xyz(), mat.normals, scaled);
        };
        auto toWorldNormal = [&](const Vec4& n) { return glNormal(n, it.scaledNormals); };
        // GL's current normal, (0, 0, 1), lights points and lines drawn without normals.
        bool currentScaled = false;
        const Vec3 currentNormal = glNormal({0, 0, 1, 0}, currentScaled);
        // Vertex v's normal and colour under the geometry's bindings in set s
        // (colour: `c` where the geometry sets none).
        auto normalOf = [&](unsigned v, unsigned s, bool isWide) -> Vec3 {
            if (!it.fileNormals) {
                if (!isWide) return it.smooth[v];
                it.scaledNormals |= currentScaled;
                return currentNormal;
            }
            unsigned ni = nb == osg::Array::BIND_OVERALL ? 0 : nb == osg::Array::BIND_PER_PRIMITIVE_SET ? s : v;
            Vec4 raw;
            return readArray4(normalArray, ni, raw) ? toWorldNormal(raw) : Vec3(0.f);
        };
        auto colorOf = [&](unsigned v, unsigned s, Vec4 c) -> Vec4 {
            if (cb == osg::Array::BIND_OFF) return c;
            unsigned ci = cb == osg::Array::BIND_OVERALL ? 0 : cb == osg::Array::BIND_PER_PRIMITIVE_SET ? s : v;
            readArray4(colorArray, ci, c);
            return c;
        };
        const uint32_t fv = it.firstVertex, ft = it.rec.firstTriangle;
        const unsigned nv = unsigned(it.world.size());
        auto vertex = [&](uint32_t local, unsigned idx, unsigned s, bool isWide) {
            const size_t v = size_t(fv) + local;
            m_scene.positions[v] = it.world[idx];
            m_scene.normals[v] = normalOf(idx, s, isWide);    // zero/NaN normals fall back to Ng when shading
            m_scene.colors[v] = colorOf(idx, s, it.current);  // GL's current colour when the geometry sets none
            Vec4 uv{0, 0, 0, 1};
            readArray4(uvArray, idx, uv);
            m_scene.uvs[v] = {uv.x, uv.y};
            if (mat.unitCount) it.emitted.push_back(idx);
        };
        std::vector<unsigned> provoking;
        unsigned provokingSet = ~0u;
        size_t setStart = 0;
        auto triangle = [&](unsigned s, size_t ordinal, const std::array<uint32_t, 3>& local) {
            const size_t tri = ft + ordinal;
            m_scene.triangles[tri] = {fv + local[0], fv + local[1], fv + local[2]};
            m_scene.triangleMaterial[tri] = it.material;
            m_scene.triangleSource[tri] = {it.drawableId, s, uint32_t(ordinal)};
            if (!mat.flat) return;
            if (s != provokingSet) {
                provokingSet = s;
                setStart = ordinal;
                provoking.clear();
                provokingVertices(*g.getPrimitiveSet(s), provoking);
                if (provoking.size() != it.sets[s].size()) provoking.clear();  // unknown mode: the last vertex
            }
            // GL's flat shading: the provoking vertex's normal and colour for the whole triangle.
            const size_t ti = ordinal - setStart;
            const unsigned pv = ti < provoking.size() && provoking[ti] < nv ? provoking[ti] : it.sets[s][ti][2];
            m_scene.flatNormals[tri] = normalOf(pv, s, false);
            m_scene.flatColors[tri] = colorOf(pv, s, Vec4{1, 1, 1, 1});
            m_scene.flatCorners[tri] = uint8_t(pv == local[0] ? 0 : pv == local[1] ? 1 : 2);
        };
        // Points and segments, each with its world radii: half of GL's pixel
        // width times the pixel footprint at the camera's view depth,
        // z * 2 tan(fovy / 2) / height.
        const StateFrame& st = *it.st;
        const bool pointSmooth = st.pointSmooth.on, lineSmooth = st.lineSmooth.on;
        auto* pt = dynamic_cast<const osg::Point*>(st.point.attr);
        auto* lw = dynamic_cast<const osg::LineWidth*>(st.lineWidth.attr);
        const float pointPx = glPixelWidth(pt ? pt->getSize() : 1.f, pointSmooth);
        const float linePx = glPixelWidth(lw ? lw->getWidth() : 1.f, lineSmooth);
        const Vec3 eye = m_scene.camera.eye;
        auto depth = [&](const Vec3& p) { return std::fabs(dot(p - eye, m_forward)); };
        const std::vector<Vec3>& world = it.world;
        uint32_t wideOrdinal = 0;
        auto point = [&](unsigned s, unsigned idx, uint32_t local) {
            PendingWide w;
            const uint32_t v = fv + local;
            w.indices = {v, v, v};
            w.material = it.material;
            w.source = {it.drawableId, s, wideOrdinal++};
            w.prim.point = true;
            w.prim.square = !pointSmooth;
            w.prim.radius[0] = w.prim.radius[1] = 0.5f * pointPx * m_pixelSpread * depth(world[idx]);
            it.wideOut.push_back(w);
        };
        auto segment = [&](unsigned s, const std::array<unsigned, 2>& seg, uint32_t a, uint32_t b) {
            PendingWide w;
            w.indices = {fv + a, fv + b, fv + b};
            w.material = it.material;
            w.source = {it.drawableId, s, wideOrdinal++};
            float px = linePx;
            if (!lineSmooth) {
                // An aliased wide line is `width` pixels across its minor
                // axis (GL 2.1, 3.4.2): x-major lines are that tall, so
                // their perpendicular width is width * cos(slope).
                const Vec3 da = world[seg[0]] - eye, db = world[seg[1]] - eye;
                const float za = dot(da, m_forward), zb = dot(db, m_forward);
                if (za > 0.f && zb > 0.f) {
                    const float dx = dot(db, m_right) / zb - dot(da, m_right) / za;
                    const float dy = dot(db, m_up) / zb - dot(da, m_up) / za;
                    const float len = std::sqrt(dx * dx + dy * dy);
                    if (len > 0.f && std::isfinite(len)) px *= std::fmax(std::fabs(dx), std::fabs(dy)) / len;
                }
            }
            w.prim.radius[0] = 0.5f * px * m_pixelSpread * depth(world[seg[0]]);
            w.prim.radius[1] = 0.5f * px * m_pixelSpread * depth(world[seg[1]]);
            it.wideOut.push_back(w);
        };
        emissionOrder(it, vertex, triangle, point, segment);
    }

public:
    /// Finishes every item the walk queued, in walk order (see Item), on
    /// `pool` where the work is per item. Throws the first error in walk order.
    void finishItems(LazyPool& pools) {
        std::vector<Item*> flat;
        size_t work = 0;
        for (Item& it : m_items)
            if (it.flat) {
                flat.push_back(&it);
                const osg::Array* v = it.g->getVertexArray();
                work += v ? v->getNumElements() : 0;
            }
        runTasks(pools.forWork(work), flat.size(), [&](size_t i) { prepareFlat(*flat[i]); });
        // Walk order: instances, materials, drawable ids, places.
        uint32_t vertices = uint32_t(m_scene.positions.size());
        m_nextTriangle = uint32_t(m_scene.triangles.size());
        size_t flatEnd = m_scene.flatNormals.size();
        size_t done = 0;
        try {
            for (Item& it : m_items) {
                ++done;
                if (it.instance) {
                    if (addInstance(*it.g, it.toWorld, it.path, *it.st)) continue;
                    it.flat = true;  // as addInstance's caller: flattened instead
                    prepareFlat(it);
                }
                if (it.error) std::rethrow_exception(it.error);
                if (it.empty) continue;
                if (!it.fileNormals && it.total > 0) m_scene.features.computedNormals = true;
                it.material = materialFor(*it.st, it.at, it.cb == osg::Array::BIND_OFF);
                if (it.cb == osg::Array::BIND_PER_VERTEX || it.cb == osg::Array::BIND_PER_PRIMITIVE_SET)
                    m_scene.features.vertexColors = true;
                it.firstVertex = vertices;
                vertices += it.vertexCount;
                it.rec.firstTriangle = m_nextTriangle;
                it.rec.triangleCount = uint32_t(it.total);
                m_nextTriangle += uint32_t(it.total);
                it.rec.material = it.material;
                if (m_scene.materials[it.material].flat && it.total > 0) flatEnd = m_nextTriangle;
                it.drawableId = uint32_t(m_scene.drawables.size());
                setPath(it.rec, it.path);
                m_scene.drawables.push_back(it.rec);
                m_graph.drawables.push_back({it.g.get(), it.path});
            }
        } catch (...) {
            mergeMessages(done);
            throw;
        }
        m_paths->seal();  // the records' paths, without the lookup that built them
        m_scene.nodePaths = m_paths;
        m_scene.drawables.shrink_to_fit();
        // Without the spare capacity of growing prototype by prototype: the
        // Embree accelerator keeps these very arrays (RenderScene::protoPositions).
        m_scene.protoPositions.shrink_to_fit();
        m_scene.protoTriangles.shrink_to_fit();
        m_scene.protoNormals.shrink_to_fit();
        m_scene.protoUvs.shrink_to_fit();
        m_scene.protoColors.shrink_to_fit();
        if (!m_instanceMatrices.empty()) {  // without the spare capacity of growing (10,000 copies)
            m_scene.instances.shrink_to_fit();
            m_instanceMatrices.shrink_to_fit();
            m_scene.instanceToWorld = std::make_shared<const std::vector<AffineMatrix>>(std::move(m_instanceMatrices));
        }
        // Sized once (not grown vertex by vertex), then filled in place.
        const size_t tris = m_nextTriangle;
        std::function<void()> grow[] = {[&] { m_scene.positions.resize(vertices); },
                                        [&] { m_scene.normals.resize(vertices); },
                                        [&] { m_scene.colors.resize(vertices); },
                                        [&] { m_scene.uvs.resize(vertices); },
                                        [&] { m_scene.triangles.resize(tris); },
                                        [&] { m_scene.triangleMaterial.resize(tris); },
                                        [&] { m_scene.triangleSource.resize(tris); },
                                        [&] {
                                            m_scene.flatNormals.resize(flatEnd, Vec3(0.f));
                                            m_scene.flatColors.resize(flatEnd, Vec4{1, 1, 1, 1});
                                            m_scene.flatCorners.resize(flatEnd, 2);
                                        }};
        ThreadPool* pool = pools.forWork(vertices + tris);
        runTasks(pool, std::size(grow), [&](size_t k) { grow[k](); });
        std::vector<Item*> emit;
        for (Item& it : m_items)
            if (it.flat && !it.empty) emit.push_back(&it);
        runTasks(pool, emit.size(), [&](size_t i) {
            Item& it = *emit[i];
            emitFlat(it);
            it.world = {};
            it.smooth = {};
            it.sets = {};
        });
        for (Item& it : m_items) {
            if (!it.flat || it.empty) continue;
            m_scene.features.scaledNormals |= it.scaledNormals;
            const Material& mat = m_scene.materials[it.material];
            if (mat.unitCount)
                for (size_t k = 0; k < it.emitted.size(); ++k)
                    m_units.emitVertexAt(mat, *it.g, it.emitted[k], readPosition(it.g->getVertexArray(), it.emitted[k]),
                                         it.firstVertex + k);
            m_wide.insert(m_wide.end(), it.wideOut.begin(), it.wideOut.end());
        }
        mergeMessages(m_items.size());
        m_items.clear();
    }

private:
    /// The walk's warnings and not-traced entries with those of the first
    /// `count` items at the places the walk met them.
    void mergeMessages(size_t count) {
        std::vector<std::string> warnings;
        std::vector<NotTraced> notTraced;
        size_t w = 0, n = 0;
        for (size_t i = 0; i < count && i < m_items.size(); ++i) {
            Item& it = m_items[i];
            for (; w < it.warnAt; ++w) warnings.push_back(std::move(m_warnings[w]));
            for (; n < it.notTracedAt; ++n) notTraced.push_back(std::move(m_scene.notTraced[n]));
            for (auto& s : it.warnings) warnings.push_back(std::move(s));
            for (auto& t : it.notTraced) notTraced.push_back(std::move(t));
            it.warnings.clear();
            it.notTraced.clear();
        }
        // After an error only what a serial walk had said by then.
        const bool all = count >= m_items.size();
        const size_t wEnd = all ? m_warnings.size() : w, nEnd = all ? m_scene.notTraced.size() : n;
        for (; w < wEnd; ++w) warnings.push_back(std::move(m_warnings[w]));
        for (; n < nEnd; ++n) notTraced.push_back(std::move(m_scene.notTraced[n]));
        m_warnings = std::move(warnings);
        m_scene.notTraced = std::move(notTraced);
    }

    std::vector<Item> m_items;
    uint32_t m_nextTriangle = 0;  // the next flattened triangle's index, while finishItems places items

    RenderScene& m_scene;
    SceneGraphBinding& m_graph;
    const ExtractOptions& m_opt;
    std::vector<std::string>& m_warnings;
    osg::Matrixd m_view, m_inverseView;
    std::vector<StateFrame> m_stack;
    std::vector<std::shared_ptr<const StateFrame>> m_frames;  // beside m_stack: its copy for queued items (or null)
    osg::ref_ptr<osg::Material> m_defaultMaterial;
    osg::ref_ptr<osg::LightModel> m_defaultLightModel;
    std::map<const osg::Texture2D*, int> m_textureIds;
    std::map<std::tuple<const void*, const void*, int, const void*, bool, uint32_t, std::tuple<float, float, float>,
                        bool, float, std::tuple<float, float, float>, int, bool, std::string, bool, bool>,
             uint32_t>
        m_materialIds;
    bool m_sawLight0 = false;
    Vec3 m_forward, m_right, m_up;  // the camera's basis, for the widths of points and lines
    float m_pixelSpread = 0;        // a pixel's angle at the image centre: 2 tan(fovy / 2) / height
    std::vector<PendingWide> m_wide;
    osg::ref_ptr<osg::BlendFunc> m_defaultBlendFunc;
    TexUnitExtractor m_units{m_scene, m_opt.maxTextureTexels};
    std::map<std::vector<const void*>, int> m_unitKeys;
    /// Instancing: paths to each geometry (counted before the walk), and the
    /// prototype made of it (kFlatten: traced flattened).
    static constexpr uint32_t kFlatten = ~0u;
    std::map<const osg::Geometry*, uint32_t> m_pathCount, m_prototypeOf;
    std::vector<AffineMatrix> m_instanceMatrices;  // RenderScene::instanceToWorld, while finishItems adds instances
    /// RenderScene::nodePaths while the records are added (on the walk's thread, in walk order).
    std::shared_ptr<NodePathTable> m_paths = std::make_shared<NodePathTable>();
    void setPath(DrawableRecord& rec, const osg::NodePath& path) {
        uint32_t e = NodePathTable::kTop;
        for (const osg::Node* n : path) e = m_paths->child(e, nodeName(*n));
        rec.path = e;
        rec.paths = m_paths.get();
    }
    NotTracedWalk m_notTracedWalk;  // what naming the state kinds keeps (core/scene/not_traced.h)

public:
    void setPathCounts(std::map<const osg::Geometry*, uint32_t> counts) { m_pathCount = std::move(counts); }
    void finishNotTracedState() { finishNotTraced(m_scene.notTraced, m_notTracedWalk); }

private:
    /// Traces path `path` to `g` as an instance of g's prototype (made on the
    /// first such path) when g is reached by more than one path and both the
    /// geometry and the path's state allow it (docs/rendering-model.md,
    /// "Instances"); false: the caller flattens it.
    bool instanceCandidate(const osg::Geometry& g, const osg::Matrixd& toWorld) const {
        auto count = m_pathCount.find(&g);
        if (count == m_pathCount.end() || count->second < 2) return false;
        // A projective matrix, or one Embree's float inverse cannot trace
        // (singular, or scaled past 1e9 either way): flattened, as GL draws it.
        return instanceMatrixRefusal(toWorld.ptr(), m_scene.origin) == nullptr;
    }

    /// Called in walk order by finishItems, with the state the walk met
    /// `path` in, for paths instanceCandidate accepted.
    bool addInstance(osg::Geometry& g, const osg::Matrixd& toWorld, const osg::NodePath& path, const StateFrame& st) {
        if (!instanceCandidate(g, toWorld)) return false;
        const double* m = toWorld.ptr();
        auto it = m_prototypeOf.find(&g);
        const uint32_t proto = it != m_prototypeOf.end() ? it->second : makePrototype(g, where(path));
        if (it == m_prototypeOf.end()) m_prototypeOf[&g] = proto;
        if (proto == kFlatten) return false;
        const Prototype& pr = m_scene.prototypes[proto];
        const std::string at = where(path);
        const uint32_t material = materialFor(st, at, !pr.colored);
        const Material& mat = m_scene.materials[material];
        if (mat.unitCount > 0 || mat.flat) return false;  // per-vertex texgen, provoking vertices: flattened
        // A copy whose normals GL lights at another length than 1 (instance hits work the length out).
        if (!instanceNormalsUnit(toWorld.ptr(), mat.normals, pr.unitNormals)) m_scene.features.scaledNormals = true;
        // The box of the prototype in the scene frame must be finite (it
        // holds every vertex of an affine instance).
        InstanceRecord in;
        const AffineMatrix affine = affinePart(m);
        const osg::Matrixd inverse = osg::Matrixd::inverse(toWorld);
        linearPart(inverse.ptr(), in.inverse);
        for (int c = 0; c < 8; ++c) {
            const Vec3d& lo = m_protoBox[proto].first;
            const Vec3d& hi = m_protoBox[proto].second;
            const Vec3d corner{c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z};
            if (!isFinite(instancePoint(affine.data(), corner, m_scene.origin)))
                throw Error(at + ": vertices are not finite after the node path's transforms");
        }
        auto* stMat = dynamic_cast<const osg::Material*>(st.material.attr);
        in.color = currentColorAfter(stMat ? *stMat : *m_defaultMaterial);
        in.prototype = proto;
        in.material = material;
        in.drawable = uint32_t(m_scene.drawables.size());
        DrawableRecord rec;
        setPath(rec, path);
        rec.firstTriangle = m_nextTriangle;
        rec.material = material;
        rec.instance = uint32_t(m_scene.instances.size());
        m_scene.instances.push_back(in);
        m_instanceMatrices.push_back(affine);
        m_scene.drawables.push_back(rec);
        m_graph.drawables.push_back({&g, path});
        return true;
    }

    /// g in its own coordinates, or kFlatten where flattening must trace it:
    /// points or lines, normals computed from world positions, bindings per
    /// primitive set, arrays too short for their binding.
    uint32_t makePrototype(osg::Geometry& g, const std::string& at) {
        if (g.containsDeprecatedData()) g.fixDeprecatedData();
        const osg::Array* verts = g.getVertexArray();
        if (!verts || verts->getNumElements() == 0 || g.getNumPrimitiveSets() == 0 || !isSupportedVertexArray(verts))
            return kFlatten;
        const unsigned nv = verts->getNumElements();
        const osg::Array* normalArray = g.getNormalArray();
        osg::Array::Binding nb = normalArray ? normalArray->getBinding() : osg::Array::BIND_OFF;
        if (nb == osg::Array::BIND_UNDEFINED) nb = osg::Array::BIND_PER_VERTEX;
        Vec4 probe;
        if (!normalArray || !readArray4(normalArray, 0, probe)) return kFlatten;
        if (nb != osg::Array::BIND_OVERALL &&
            !(nb == osg::Array::BIND_PER_VERTEX && normalArray->getNumElements() >= nv))
            return kFlatten;
        const osg::Array* colorArray = g.getColorArray();
        osg::Array::Binding cb = colorArray ? colorArray->getBinding() : osg::Array::BIND_OFF;
        if (cb == osg::Array::BIND_UNDEFINED) cb = osg::Array::BIND_PER_VERTEX;
        if (colorArray && colorArray->getNumElements() == 0) cb = osg::Array::BIND_OFF;
        if (cb != osg::Array::BIND_OFF && !readArray4(colorArray, 0, probe)) return kFlatten;
        if (cb == osg::Array::BIND_PER_PRIMITIVE_SET ||
            (cb == osg::Array::BIND_PER_VERTEX && colorArray->getNumElements() < nv))
            return kFlatten;
        std::vector<std::array<unsigned, 3>> tris;
        std::vector<ProtoSetRun> runs;  // RenderScene::protoSetRuns, relative to the prototype's first triangle
        for (unsigned s = 0; s < g.getNumPrimitiveSets(); ++s) {
            const osg::PrimitiveSet* ps = g.getPrimitiveSet(s);
            if (!ps) continue;
            WideCollector wide;
            ps->accept(wide);
            if (!wide.points.empty() || !wide.segments.empty() || wide.otherMode) return kFlatten;
            const size_t before = tris.size();
            GlTriangleIndexFunctor<TriangleCollector> f;
            f.out = &tris;
            ps->accept(f);
            for (size_t k = before; k < tris.size(); ++k)
                for (unsigned idx : tris[k])
                    if (idx >= nv) return kFlatten;  // addGeometry names the bad index
            if (tris.size() > before) runs.push_back({uint32_t(before), s});
        }
        if (tris.empty()) return kFlatten;
        Prototype p;
        p.firstTriangle = uint32_t(m_scene.protoTriangles.size());
        p.triangleCount = uint32_t(tris.size());
        p.firstVertex = uint32_t(m_scene.protoPositions.size());
        p.vertexCount = nv;
        p.colored = cb != osg::Array::BIND_OFF;
        const osg::Array* uvArray = g.getTexCoordArray(0);
        Vec3d lo{1e308, 1e308, 1e308}, hi{-1e308, -1e308, -1e308};
        std::vector<Vec3d>& protoPositions = m_scene.protoPositions.mut();
        for (unsigned i = 0; i < nv; ++i) {
            const osg::Vec3d pos = readPosition(verts, i);
            const Vec3d l{pos.x(), pos.y(), pos.z()};
            if (!isFinite(l)) {
                Vec4 raw;
                readArray4(verts, i, raw);
                std::ostringstream msg;
                msg << at << ": vertex " << i << " is not finite (" << raw.x << ", " << raw.y << ", " << raw.z << ")";
                throw Error(msg.str());
            }
            lo = {std::min(lo.x, l.x), std::min(lo.y, l.y), std::min(lo.z, l.z)};
            hi = {std::max(hi.x, l.x), std::max(hi.y, l.y), std::max(hi.z, l.z)};
            protoPositions.push_back(l);
            Vec4 n;
            readArray4(normalArray, nb == osg::Array::BIND_OVERALL ? 0 : i, n);
            m_scene.protoNormals.push_back(n.xyz());
            p.unitNormals = p.unitNormals && unitLength(length(Vec3d(n.xyz())));
            Vec4 uv{0, 0, 0, 1};
            readArray4(uvArray, i, uv);
            m_scene.protoUvs.push_back({uv.x, uv.y});
            Vec4 c{1, 1, 1, 1};
            if (p.colored) readArray4(colorArray, cb == osg::Array::BIND_OVERALL ? 0 : i, c);
            m_scene.protoColors.push_back(c);
        }
        if (cb == osg::Array::BIND_PER_VERTEX) m_scene.features.vertexColors = true;
        std::vector<std::array<uint32_t, 3>>& protoTriangles = m_scene.protoTriangles.mut();
        for (const auto& t : tris)
            protoTriangles.push_back({p.firstVertex + t[0], p.firstVertex + t[1], p.firstVertex + t[2]});
        for (ProtoSetRun r : runs) m_scene.protoSetRuns.push_back({p.firstTriangle + r.firstTriangle, r.primitiveSet});
        m_protoBox.push_back({lo, hi});
        m_scene.prototypes.push_back(p);
        return uint32_t(m_scene.prototypes.size() - 1);
    }
    std::vector<std::pair<Vec3d, Vec3d>> m_protoBox;  // object-space box per prototype

public:
    void finishUnits() { m_units.finish(); }
};

/// The node paths extraction's walk takes to each osg::Geometry (billboards'
/// drawables, oriented per eye, are not counted: they are always flattened).
class GeometryPathCounter : public osg::NodeVisitor {
public:
    GeometryPathCounter() : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN) {}
    void apply(osg::Node& node) override {
        osg::Group* fx = std::strcmp(node.libraryName(), "osgFX") == 0 ? node.asGroup() : nullptr;
        if (fx) {
            for (unsigned i = 0; i < fx->getNumChildren(); ++i) fx->getChild(i)->accept(*this);
        } else {
            traverse(node);
        }
    }
    void apply(osg::Camera& cam) override {
        bool nestedInView = cam.getReferenceFrame() == osg::Transform::RELATIVE_RF &&
                            cam.getRenderOrder() == osg::Camera::NESTED_RENDER;
        if (!nestedInView && getNodePath().size() > 1) return;
        apply(static_cast<osg::Node&>(cam));
    }
    void apply(osg::Billboard&) override {}
    void apply(osg::Drawable& d) override {
        const osg::Geometry* g = d.asGeometry();
        if (!g) return;
        ++counts[g];
        // A path through a node of ExtractOptions::instancedSubgraphs counts
        // twice: its geometry becomes a prototype even when reached once.
        for (const osg::Node* n : getNodePath())
            if (std::find(forced.begin(), forced.end(), static_cast<const void*>(n)) != forced.end()) {
                ++counts[g];
                break;
            }
    }
    std::map<const osg::Geometry*, uint32_t> counts;
    std::vector<const void*> forced;
};

/// Refuses vertex indices past the vertex array before anything computes a
/// bound: OSG's own bound computation (ComputeBound, reached through the
/// first getBound()) reads the vertex at every index unchecked, so a file
/// with a bad index would crash there instead of getting an error message.
/// All children are checked, active or not, because bounds include them all.
class IndexCheckVisitor : public osg::NodeVisitor {
public:
    explicit IndexCheckVisitor(const std::string& file) : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN), m_file(file) {}

    /// Each geometry is checked once, on its first path (the one a serial
    /// check names): a shared mesh is not read again for every copy.
    void apply(osg::Drawable& d) override {
        osg::Geometry* g = d.asGeometry();
        const osg::Array* verts = g ? g->getVertexArray() : nullptr;
        if (!verts || verts->getNumElements() == 0) return;  // OSG draws and bounds nothing
        if (!m_seen.insert(g).second) return;
        for (unsigned s = 0; s < g->getNumPrimitiveSets(); ++s)
            if (osg::PrimitiveSet* ps = g->getPrimitiveSet(s)) {
                trimPartialPrimitive(ps);
                dropEmptyLineLoops(ps);
            }
        m_found.push_back({g, getNodePath()});
        for (unsigned s = 0; s < g->getNumPrimitiveSets(); ++s)
            if (const osg::PrimitiveSet* ps = g->getPrimitiveSet(s)) m_indices += ps->getNumIndices();
    }

    /// Checks what the walk found, on `pool`; throws the first error in walk order.
    void check(LazyPool& pools) const {
        std::vector<std::string> errors(m_found.size());
        runTasks(pools.forWork(m_indices), m_found.size(),
                 [&](size_t i) { errors[i] = checkGeometry(*m_found[i].first, m_found[i].second); });
        for (const std::string& e : errors)
            if (!e.empty()) throw Error(e);
    }

private:
    /// The message for g's first index past its vertex array, or empty.
    std::string checkGeometry(const osg::Geometry& g, const osg::NodePath& path) const {
        const unsigned nv = g.getVertexArray()->getNumElements();
        for (unsigned s = 0; s < g.getNumPrimitiveSets(); ++s) {
            const osg::PrimitiveSet* ps = g.getPrimitiveSet(s);
            if (!ps) continue;
            if (ps->getType() == osg::PrimitiveSet::DrawArraysPrimitiveType ||
                ps->getType() == osg::PrimitiveSet::DrawArrayLengthsPrimitiveType) {
                // Consecutive indices from first: check the last one, not a
                // loop over a count a corrupt file may set to 2^31.
                const uint64_t n = ps->getNumIndices();
                const uint64_t last = n ? uint64_t(ps->index(0)) + n - 1 : 0;
                if (n == 0 || last < nv) continue;
                std::ostringstream msg;
                msg << m_file << ": " << nodePathString(path) << ": primitive set " << s << " uses vertex index "
                    << last << " (it draws " << ps->index(0) << " to " << last << ") but the vertex array has " << nv
                    << " vertices";
                return msg.str();
            }
            for (unsigned i = 0, n = ps->getNumIndices(); i < n; ++i) {
                unsigned idx = ps->index(i);
                if (idx < nv) continue;
                std::ostringstream msg;
                msg << m_file << ": " << nodePathString(path) << ": primitive set " << s << " uses vertex index " << idx
                    << " but the vertex array has " << nv << " vertices";
                return msg.str();
            }
        }
        return {};
    }

    std::set<const osg::Geometry*> m_seen;
    std::vector<std::pair<const osg::Geometry*, osg::NodePath>> m_found;
    size_t m_indices = 0;

    /// GL_TRIANGLES elements whose count is no multiple of 3: GL draws the
    /// complete triangles and ignores the rest, but OSG's triangle functors
    /// (extraction, its kd-tree, its intersectors) read a whole triangle past
    /// the last index. Dropping the incomplete one changes nothing GL draws.
    /// An empty GL_LINE_LOOP run draws nothing, but OSG's functors close it
    /// with the segment (first - 1, first): the kd-tree builder then reads
    /// vertex 2^32 - 1. A loop of DrawArrays with count 0 becomes the empty
    /// strip it draws as, and zero lengths leave a DrawArrayLengths loop;
    /// neither changes what GL draws or any index.
    static void dropEmptyLineLoops(osg::PrimitiveSet* ps) {
        if (ps->getMode() != GL_LINE_LOOP) return;
        if (auto* da = dynamic_cast<osg::DrawArrays*>(ps)) {
            if (da->getCount() == 0) da->setMode(GL_LINE_STRIP);
        } else if (auto* dl = dynamic_cast<osg::DrawArrayLengths*>(ps)) {
            const size_t n = dl->size();
            dl->erase(std::remove(dl->begin(), dl->end(), GLsizei(0)), dl->end());
            if (dl->size() != n) dl->dirty();
        }
    }

    /// GL ignores an incomplete last triangle or line; OSG's index functors
    /// read a whole one past the array (for a line the kd-tree builder then
    /// reads the vertex at that garbage index).
    static void trimPartialPrimitive(osg::PrimitiveSet* ps) {
        osg::DrawElements* de = ps->getDrawElements();
        const unsigned size = ps->getMode() == GL_TRIANGLES ? 3u : ps->getMode() == GL_LINES ? 2u : 0u;
        if (!de || size == 0) return;
        const unsigned n = de->getNumIndices();
        if (n % size == 0) return;
        de->resizeElements(n - n % size);
        de->dirty();
    }

    std::string m_file;
};

void computeFeatures(RenderScene& s) {
    SceneFeatures& f = s.features;
    f.textures = !s.textures.empty();
    f.pointsLines = !s.widePrims.empty();
    for (const auto& l : s.lights) {
        f.spotLights |= l.isSpot();
        f.attenuatedLights |= l.isAttenuated();
        f.directionalLights |= l.directional;
        f.headlight |= l.headlight;
    }
    for (const auto& m : s.materials) {
        f.mirrors |= m.isMirror();
        f.dielectrics |= m.refractiveIndex > 0.f;
        f.twoSidedLighting |= m.twoSided;
        f.unlitGeometry |= !m.lighting;
        f.nonCastingShadows |= !m.castShadow;
    }
    finishRasterState(s);
}

}  // namespace

bool lightSourceIsRelative(const osg::LightSource& ls) {
    return LightSourceFrame::relative(ls);
}

std::vector<std::string> SceneFeatures::list() const {
    std::vector<std::string> v;
    auto add = [&](bool b, const char* n) {
        if (b) v.push_back(n);
    };
    add(textures, "textures");
    add(spotLights, "spot-lights");
    add(attenuatedLights, "attenuated-lights");
    add(directionalLights, "directional-lights");
    add(headlight, "headlight");
    add(mirrors, "mirrors");
    add(dielectrics, "dielectrics");
    add(vertexColors, "vertex-colors");
    add(twoSidedLighting, "two-sided-lighting");
    add(unlitGeometry, "unlit-geometry");
    add(nonCastingShadows, "non-casting-shadows");
    add(texGen, "texgen");
    add(multiTexture, "multi-texture");
    add(cubeMaps, "cube-maps");
    add(texCombine, "texture-combiners");
    add(computedNormals, "computed-normals");
    add(scaledNormals, "scaled-normals");
    add(blending, "blending");
    add(alphaTest, "alpha-test");
    add(faceCulling, "face-culling");
    add(flatShading, "flat-shading");
    add(fog, "fog");
    add(pointsLines, "points-lines");
    return v;
}

RenderScene extractScene(osg::Node* root, const std::string& sourceFile, const ExtractOptions& options,
                         std::vector<std::string>& warnings, SceneGraphBinding* graph) {
    if (!root) throw Error(sourceFile + ": no scene graph");
    checkGraphStructure(root, sourceFile);  // OSG's traversals below recurse
    poseSceneAtTime(root, options.time);    // what the viewer's update traversal shows at that time
    RenderScene scene;
    SceneGraphBinding binding;
    binding.root = root;
    scene.sourceFile = sourceFile;

    // Per-geometry work runs on a pool of the render's thread count (the
    // OSG walks themselves stay serial: each node's state depends on its
    // parents'); the scene is the same for any count.
    const int threads = options.threads > 0 ? options.threads : ThreadPool::hardwareThreads();
    LazyPool pool(threads, options.minParallelWork);
    IndexCheckVisitor indexCheck(sourceFile);
    root->accept(indexCheck);
    indexCheck.check(pool);
    // Before flattening allocates it, and after the index check: counting
    // runs OSG's triangle functors, which trust a primitive set's count.
    checkFlattenBudget(root, sourceFile, options.memoryBudgetBytes, options.instancing);
    const osg::BoundingSphere& bs = root->getBound();
    if (bs.valid()) {
        // A scene far from the world origin (farther than 16 radii) gets its
        // own frame, centred on its bound: float keeps ~7 digits, so world
        // coordinates of 1e5 would round vertices of a 10-unit scene to
        // 0.008 and at 1e7 to 1 unit, while the offsets from the bound
        // centre keep full precision. Extraction computes world positions in
        // double (osg::Matrixd) and subtracts the origin before rounding.
        osg::Vec3d c = bs.center();
        if (std::isfinite(c.length()) && std::isfinite(bs.radius()) && c.length() > 16.0 * double(bs.radius()) &&
            c.length() > 1e3)
            scene.origin = {std::round(c.x()), std::round(c.y()), std::round(c.z())};
        scene.boundCenter = scene.toScene({c.x(), c.y(), c.z()});
        scene.boundRadius = float(bs.radius());
    }
    float aspect = float(options.width) / float(options.height);
    scene.camera =
        applyOverride(homeCamera(scene.boundCenter, scene.boundRadius, aspect), options.camera, scene.origin);
    // A non-finite vertex makes the bound, and so the home camera, non-finite.
    // Say so only after the traversal has had the chance to name the vertex.
    bool cameraFinite = isFinite(scene.camera.eye) && isFinite(scene.camera.center) && isFinite(scene.camera.up);
    if (cameraFinite && !(length(scene.camera.center - scene.camera.eye) > 0.f))
        throw Error(sourceFile + ": the camera's eye and centre coincide");
    osg::Matrixd view;  // identity while the camera is not finite (the scene is refused below)
    if (cameraFinite) {
        // The view matrix works in world coordinates (billboards, ABSOLUTE_RF lights).
        Vec3d e = options.camera.eye ? *options.camera.eye : scene.toWorld(scene.camera.eye);
        Vec3d ce = options.camera.center ? *options.camera.center : scene.toWorld(scene.camera.center);
        osg::Vec3d eye(e.x, e.y, e.z), center(ce.x, ce.y, ce.z);
        // The tracer's own camera basis: its up is made perpendicular to the
        // view and replaced when parallel to it (a top-down view with the
        // default Z up), where lookAt with the raw up would be singular.
        Vec3 forward, right, camUp;
        cameraBasis(scene.camera, forward, right, camUp);
        view = osg::Matrixd::lookAt(eye, center, osg::Vec3d(camUp.x, camUp.y, camUp.z));
    }

    ExtractVisitor v(scene, binding, options, warnings, view);
    scene.instancing = options.instancing;
    if (options.instancing) {
        GeometryPathCounter counter;
        counter.forced = options.instancedSubgraphs;
        root->accept(counter);
        v.setPathCounts(std::move(counter.counts));
    }
    std::exception_ptr walkError;  // raised after the items queued before it, which come first
    try {
        root->accept(v);
    } catch (...) {
        walkError = std::current_exception();
    }
    v.finishItems(pool);
    if (walkError) std::rethrow_exception(walkError);
    v.finishUnits();
    v.appendWide();
    v.finishNotTracedState();
    // Particle systems are listed under not_traced (and warned about once);
    // a scene of nothing else says so in its error.
    std::vector<std::string> particles;
    listUntracedParticleSystems(root, particles);
    if (!cameraFinite)
        throw Error(sourceFile +
                    ": the scene's bounding sphere is not finite, so it has no home camera "
                    "(give one with --eye and --center)");

    if (scene.triangles.empty() && scene.instances.empty())
        throw Error(sourceFile + ": the scene has no triangles to trace (" + std::to_string(scene.nodeCount) +
                    " nodes, no osg::Geometry with triangle, line or point primitives" +
                    (particles.empty() ? std::string() : "; " + particles.front()) + ")");

    if (options.headlight && !v.sawLight0()) {
        // osg::View's HEADLIGHT: light 0 at (0,0,1,0) in eye space, ambient 0,
        // diffuse 0.8, specular 1.
        Light h;
        h.name = "headlight";
        h.lightNum = 0;
        h.headlight = true;
        h.directional = true;
        h.direction = normalize(scene.camera.eye - scene.camera.center);
        h.ambient = {0, 0, 0, 1};
        h.diffuse = {0.8f, 0.8f, 0.8f, 1};
        h.specular = {1, 1, 1, 1};
        scene.lights.insert(scene.lights.begin(), h);
    }
    computeFeatures(scene);
    for (auto& w : notTracedWarnings(scene.notTraced)) warnings.push_back(std::move(w));
    if (graph) *graph = std::move(binding);
    return scene;
}

}  // namespace specula

#include "core/scene/not_traced.h"

#include <algorithm>
#include <cstring>
#include <osg/AutoTransform>
#include <osg/ColorMask>
#include <osg/CullFace>
#include <osg/Depth>
#include <osg/Drawable>
#include <osg/Fog>
#include <osg/Geometry>
#include <osg/LOD>
#include <osg/LineStipple>
#include <osg/LogicOp>
#include <osg/Point>
#include <osg/PointSprite>
#include <osg/PolygonMode>
#include <osg/Program>
#include <osg/Stencil>
#include <osg/StencilTwoSided>
#include <osg/TexEnvFilter>

#include "core/base/error.h"
#include "core/scene/extract_text.h"
#include "core/scene/graph_checks.h"

namespace specula {

namespace {

// One line per kind. Kinds are matched by the OSG library and class names
// (Object::libraryName / className), so extraction needs no link to osgFX,
// osgShadow or osgParticle (osgText::Text is traced: core/scene/extract_text.h).
const std::vector<NotTracedKind> kKinds = {
    {"glsl-program", "GLSL program (osg::Program): traced with the fixed-function state beneath it"},
    {"osgfx-effect", "osgFX effect: its children are traced without the effect's passes"},
    {"osgshadow-technique",
     "osgShadow scene: its children are traced with the tracer's own shadow rays, not the "
     "technique's shadow maps or volumes"},
    {"osgparticle-system", "osgParticle system: its particles are not drawn"},
    {"osgtext", "osgText drawable other than osgText::Text (Text3D, FadeText) or a label under a Billboard: not drawn"},
    {"osgtext-effect",
     "osgText backdrop (shadow, outline) or bounding-box decoration: the label's glyphs are traced without it"},
    {"drawable-not-geometry", "drawable that is not an osg::Geometry: not drawn"},
    {"primitive-mode", "primitive set of a mode the tracer has no primitive for (adjacency, patches): not drawn"},
    {"camera-outside-view", "camera that renders outside the view (render to texture, absolute-frame HUD): skipped"},
    // Fixed-function state and nodes the tracer does not reproduce
    // (docs/rendering-model.md, section 22, has the traced and the harmless ones).
    {"polygon-mode", "osg::PolygonMode LINE or POINT: GL draws outlines or vertices, the tracer fills the faces"},
    {"clip-plane", "clip plane (osg::ClipNode, osg::ClipPlane, GL_CLIP_PLANEi): GL clips, the tracer does not"},
    {"texgen-node", "osg::TexGenNode: its positional TexGen is not applied"},
    {"texture-target", "1D, 3D or rectangle texture (Texture1D, Texture3D, TextureRectangle): not sampled"},
    {"texture-sampler",
     "osg::Sampler, or a TexEnvFilter LOD bias: textures are sampled with the texture's own parameters"},
    {"depth-state",
     "osg::Depth function other than LESS/LEQUAL, depth writes off outside the sorted transparent bin, a depth "
     "range other than 0-1, or GL_DEPTH_TEST off: the tracer shows the nearest surface"},
    {"color-mask", "osg::ColorMask with a channel off: the tracer writes every channel"},
    {"stencil", "stencil test (osg::Stencil, StencilTwoSided, GL_STENCIL_TEST): not applied"},
    {"stipple", "line or polygon stipple (osg::LineStipple, osg::PolygonStipple): drawn solid"},
    {"logic-op", "osg::LogicOp other than COPY: the fragment is written as it is"},
    {"point-state", "point sprites or point distance attenuation: points are discs or squares of the Point size"},
    {"view-state",
     "viewport, scissor, clip control, depth range or frame buffer set in a state set: the whole view is traced"},
    {"light-state", "osg::Light set in a state set rather than by a LightSource: not lit by"},
    {"arb-program", "ARB vertex or fragment program: traced with the fixed-function state beneath it"},
    {"fog-coordinate", "Fog from the fog-coordinate array (FOG_COORDINATE): fogged by fragment depth instead"},
    {"secondary-color", "secondary colour array (GL_COLOR_SUM): not added"},
    {"auto-transform", "osg::AutoTransform turned to the screen or scaled to pixels: traced unturned and unscaled"},
    {"projection-node", "osg::Projection: its children are traced with the camera's projection"},
    {"lod-pixel-size", "osg::LOD by pixel size on screen: the tracer takes its finest level"},
    {"primitive-restart", "primitive restart (GL_PRIMITIVE_RESTART): strips are not cut at the restart index"},
};

struct ByLibrary {
    const char* library;
    const char* className;  // nullptr: any class of the library
    const char* kind;
};

// Nodes and drawables recognised by their library (first match wins).
const ByLibrary kByLibrary[] = {
    {"osgFX", nullptr, "osgfx-effect"},
    {"osgShadow", "ShadowedScene", "osgshadow-technique"},
    {"osgParticle", "ParticleSystem", "osgparticle-system"},
    {"osgText", nullptr, "osgtext"},
};

// State-set checks. A mode is "on" or "off" only where this state set sets
// it; an attribute counts unless the same state set switches its mode off.
bool modeSet(const osg::StateSet& ss, GLenum mode, bool on) {
    const unsigned v = ss.getMode(mode);
    if (v & osg::StateAttribute::INHERIT) return false;
    return ((v & osg::StateAttribute::ON) != 0) == on;
}
bool modeOn(const osg::StateSet& ss, GLenum mode) {
    return modeSet(ss, mode, true);
}
bool modeOff(const osg::StateSet& ss, GLenum mode) {
    return modeSet(ss, mode, false);
}
bool textureModeSet(const osg::StateSet& ss, unsigned unit, GLenum mode, bool on) {
    const unsigned v = ss.getTextureMode(unit, mode);
    if (v & osg::StateAttribute::INHERIT) return false;
    return ((v & osg::StateAttribute::ON) != 0) == on;
}
bool isClass(const osg::Object* o, const char* cls) {
    return o && std::strcmp(o->libraryName(), "osg") == 0 && std::strcmp(o->className(), cls) == 0;
}

#ifndef GL_TEXTURE_3D
#define GL_TEXTURE_3D 0x806F
#endif
#ifndef GL_TEXTURE_RECTANGLE
#define GL_TEXTURE_RECTANGLE 0x84F5
#endif
#ifndef GL_PRIMITIVE_RESTART
#define GL_PRIMITIVE_RESTART 0x8F9D
#endif
#ifndef GL_CLIP_PLANE0
#define GL_CLIP_PLANE0 0x3000
#endif

/// The kinds one state set holds (docs/rendering-model.md, section 22):
/// only attributes and modes whose values change what GL draws.
void noteState(std::vector<NotTraced>& out, const osg::StateSet& ss, const osg::NodePath& path) {
    using SA = osg::StateAttribute;
    if (auto* pm = dynamic_cast<const osg::PolygonMode*>(ss.getAttribute(SA::POLYGONMODE))) {
        // Back faces culled by the same state set are never drawn in any mode.
        auto* cf = dynamic_cast<const osg::CullFace*>(ss.getAttribute(SA::CULLFACE));
        const bool backCulled = modeOn(ss, GL_CULL_FACE) && cf && cf->getMode() == osg::CullFace::BACK;
        if (pm->getMode(osg::PolygonMode::FRONT) != osg::PolygonMode::FILL ||
            (pm->getMode(osg::PolygonMode::BACK) != osg::PolygonMode::FILL && !backCulled))
            noteNotTraced(out, "polygon-mode", path);
    }
    // Modes alone: GL's default plane (0, 0, 0, 0), stencil (ALWAYS),
    // stipples (solid), scissor box (the window) and logic op (COPY) change
    // nothing; the state set with the attribute is named.
    bool clip = false;
    for (unsigned i = 0; i < 8; ++i) clip |= ss.getAttribute(SA::CLIPPLANE, i) && !modeOff(ss, GL_CLIP_PLANE0 + i);
    if (clip) noteNotTraced(out, "clip-plane", path);
    const unsigned units = unsigned(std::max(ss.getTextureAttributeList().size(), ss.getTextureModeList().size()));
    bool target = false, sampler = false;
    for (unsigned u = 0; u < units; ++u) {
        const SA* tex = ss.getTextureAttribute(u, SA::TEXTURE);
        const struct {
            const char* cls;
            GLenum mode;
        } fixedTargets[] = {
            {"Texture1D", GL_TEXTURE_1D}, {"Texture3D", GL_TEXTURE_3D}, {"TextureRectangle", GL_TEXTURE_RECTANGLE}};
        for (const auto& t : fixedTargets) target |= isClass(tex, t.cls) && !textureModeSet(ss, u, t.mode, false);
        sampler |= ss.getTextureAttribute(u, SA::SAMPLER) != nullptr;
        if (auto* f = dynamic_cast<const osg::TexEnvFilter*>(ss.getTextureAttribute(u, SA::TEXENVFILTER)))
            sampler |= f->getLodBias() != 0.f;
    }
    if (target) noteNotTraced(out, "texture-target", path);
    if (sampler) noteNotTraced(out, "texture-sampler", path);
    bool depth = modeOff(ss, GL_DEPTH_TEST);
    if (auto* d = dynamic_cast<const osg::Depth*>(ss.getAttribute(SA::DEPTH))) {
        // LEQUAL differs from LESS only between surfaces at equal depth,
        // where GL's choice is draw order and rounding, not the image's.
        depth |= d->getFunction() != osg::Depth::LESS && d->getFunction() != osg::Depth::LEQUAL;
        depth |= d->getZNear() != 0.0 || d->getZFar() != 1.0;
        // Writes off under blending in the depth-sorted transparent bin: GL
        // blends back to front, as the tracer does along the ray.
        const bool sortedBlend = modeOn(ss, GL_BLEND) && ss.getRenderingHint() == osg::StateSet::TRANSPARENT_BIN;
        depth |= !d->getWriteMask() && !sortedBlend;
    }
    if (depth) noteNotTraced(out, "depth-state", path);
    if (auto* m = dynamic_cast<const osg::ColorMask*>(ss.getAttribute(SA::COLORMASK)))
        if (!m->getRedMask() || !m->getGreenMask() || !m->getBlueMask() || !m->getAlphaMask())
            noteNotTraced(out, "color-mask", path);
    // A stencil test that always passes changes nothing drawn (what it
    // writes matters only to a later test, which is named where it is).
    bool stencil = false;
    if (auto* st = dynamic_cast<const osg::Stencil*>(ss.getAttribute(SA::STENCIL)))
        stencil = st->getFunction() != osg::Stencil::ALWAYS;
    if (auto* st = dynamic_cast<const osg::StencilTwoSided*>(ss.getAttribute(SA::STENCIL)))
        stencil = st->getFunction(osg::StencilTwoSided::FRONT) != osg::StencilTwoSided::ALWAYS ||
                  st->getFunction(osg::StencilTwoSided::BACK) != osg::StencilTwoSided::ALWAYS;
    if (stencil && !modeOff(ss, GL_STENCIL_TEST)) noteNotTraced(out, "stencil", path);
    const auto* ls = dynamic_cast<const osg::LineStipple*>(ss.getAttribute(SA::LINESTIPPLE));
    if ((ls && ls->getPattern() != 0xffff && !modeOff(ss, GL_LINE_STIPPLE)) ||
        (ss.getAttribute(SA::POLYGONSTIPPLE) && !modeOff(ss, GL_POLYGON_STIPPLE)))
        noteNotTraced(out, "stipple", path);
    if (auto* op = dynamic_cast<const osg::LogicOp*>(ss.getAttribute(SA::LOGICOP)))
        if (op->getOpcode() != osg::LogicOp::COPY && !modeOff(ss, GL_COLOR_LOGIC_OP))
            noteNotTraced(out, "logic-op", path);
    bool points = modeOn(ss, GL_POINT_SPRITE_ARB) ||
                  (ss.getTextureAttribute(0, SA::POINTSPRITE) && !modeOff(ss, GL_POINT_SPRITE_ARB));
    if (auto* p = dynamic_cast<const osg::Point*>(ss.getAttribute(SA::POINT)))
        points |= p->getDistanceAttenuation() != osg::Vec3(1, 0, 0);
    if (points) noteNotTraced(out, "point-state", path);
    if (ss.getAttribute(SA::VIEWPORT) || ss.getAttribute(SA::CLIPCONTROL) || ss.getAttribute(SA::VIEWPORTINDEXED) ||
        ss.getAttribute(SA::SCISSORINDEXED) || ss.getAttribute(SA::DEPTHRANGEINDEXED) ||
        ss.getAttribute(SA::FRAME_BUFFER_OBJECT) || (ss.getAttribute(SA::SCISSOR) && !modeOff(ss, GL_SCISSOR_TEST)))
        noteNotTraced(out, "view-state", path);
    for (const auto& [key, pair] : ss.getAttributeList())
        if (key.first == SA::LIGHT && pair.first.valid()) {
            noteNotTraced(out, "light-state", path);
            break;
        }
    if (ss.getAttribute(SA::VERTEXPROGRAM) || ss.getAttribute(SA::FRAGMENTPROGRAM))
        noteNotTraced(out, "arb-program", path);
    if (auto* fog = dynamic_cast<const osg::Fog*>(ss.getAttribute(SA::FOG)))
        if (fog->getFogCoordinateSource() == osg::Fog::FOG_COORDINATE && !modeOff(ss, GL_FOG))
            noteNotTraced(out, "fog-coordinate", path);
    // GL's default restart index is 0: the mode alone cuts strips.
    if (modeOn(ss, GL_PRIMITIVE_RESTART) ||
        (ss.getAttribute(SA::PRIMITIVERESTARTINDEX) && !modeOff(ss, GL_PRIMITIVE_RESTART)))
        noteNotTraced(out, "primitive-restart", path);
}

bool known(const char* kind) {
    for (const auto& k : kKinds)
        if (std::strcmp(k.kind, kind) == 0) return true;
    return false;
}

}  // namespace

const std::vector<NotTracedKind>& notTracedKinds() {
    return kKinds;
}

void noteNotTraced(std::vector<NotTraced>& out, const char* kind, const osg::NodePath& path) {
    if (!known(kind)) throw Error(std::string("internal: unknown not-traced kind '") + kind + "'");
    NotTraced item{kind, nodePathString(path)};
    for (const auto& o : out)
        if (o.kind == item.kind && o.path == item.path) return;
    out.push_back(std::move(item));
}

void noteNotTracedNode(std::vector<NotTraced>& out, const osg::Node& node, const osg::NodePath& path) {
    if (const osg::Drawable* d = node.asDrawable(); d && isTracedText(*d)) {
        // Its own shader is what the traced glyphs reproduce.
        if (textOmission(*d)) noteNotTraced(out, "osgtext-effect", path);
        return;
    }
    const char* lib = node.libraryName();
    const char* cls = node.className();
    for (const auto& b : kByLibrary)
        if (std::strcmp(lib, b.library) == 0 && (!b.className || std::strcmp(cls, b.className) == 0)) {
            noteNotTraced(out, b.kind, path);  // its own shaders (osgText's) are part of that kind
            return;
        }
    if (const osg::StateSet* ss = node.getStateSet()) {
        if (ss->getAttribute(osg::StateAttribute::PROGRAM)) noteNotTraced(out, "glsl-program", path);
        noteState(out, *ss, path);
    }
    const osg::Drawable* d = node.asDrawable();
    if (d && !d->asGeometry()) noteNotTraced(out, "drawable-not-geometry", path);
    if (const osg::Geometry* g = d ? d->asGeometry() : nullptr)
        if (const osg::Array* sc = g->getSecondaryColorArray(); sc && sc->getNumElements() > 0)
            noteNotTraced(out, "secondary-color", path);
    if (std::strcmp(lib, "osg") != 0) return;
    if (std::strcmp(cls, "ClipNode") == 0) noteNotTraced(out, "clip-plane", path);
    if (std::strcmp(cls, "TexGenNode") == 0) noteNotTraced(out, "texgen-node", path);
    if (std::strcmp(cls, "Projection") == 0) noteNotTraced(out, "projection-node", path);
    if (auto* at = dynamic_cast<const osg::AutoTransform*>(&node))
        if (at->getAutoRotateMode() != osg::AutoTransform::NO_ROTATION || at->getAutoScaleToScreen())
            noteNotTraced(out, "auto-transform", path);
    if (auto* lod = dynamic_cast<const osg::LOD*>(&node))
        if (lod->getRangeMode() == osg::LOD::PIXEL_SIZE_ON_SCREEN && lod->getNumChildren() > 0)
            noteNotTraced(out, "lod-pixel-size", path);
}

std::vector<std::string> notTracedWarnings(const std::vector<NotTraced>& items) {
    std::vector<std::string> lines;
    for (const auto& k : kKinds) {
        std::vector<const NotTraced*> of;
        for (const auto& i : items)
            if (i.kind == k.kind) of.push_back(&i);
        if (of.empty()) continue;
        std::string line = "not traced (" + std::string(k.kind) + "): " + std::to_string(of.size()) + " " + k.what +
                           "; at " + of[0]->path;
        for (size_t i = 1; i < std::min<size_t>(of.size(), 3); ++i) line += ", " + of[i]->path;
        if (of.size() > 3) line += " and " + std::to_string(of.size() - 3) + " more";
        lines.push_back(line);
    }
    return lines;
}

}  // namespace specula

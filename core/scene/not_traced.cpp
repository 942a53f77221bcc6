#include "core/scene/not_traced.h"

#include <algorithm>
#include <cstring>
#include <osg/AutoTransform>
#include <osg/ClipNode>
#include <osg/ColorMask>
#include <osg/CullFace>
#include <osg/Depth>
#include <osg/Drawable>
#include <osg/Fog>
#include <osg/FragmentProgram>
#include <osg/Geometry>
#include <osg/LineStipple>
#include <osg/LogicOp>
#include <osg/Point>
#include <osg/PointSprite>
#include <osg/PolygonMode>
#include <osg/Program>
#include <osg/Stencil>
#include <osg/StencilTwoSided>
#include <osg/TexEnvFilter>
#include <osg/VertexProgram>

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

// Keys of NotTracedState's slots: what kind of entry, the texture unit, the
// attribute's member (light or plane number) and the type or GL mode.
enum SlotClass : uint64_t { kAttr = 0, kMode = 1, kTexAttr = 2, kTexMode = 3 };

uint64_t slotKey(SlotClass c, unsigned unit, unsigned member, unsigned typeOrMode) {
    return (uint64_t(c) << 60) | (uint64_t(unit & 0xfffu) << 48) | (uint64_t(member & 0xffffu) << 32) | typeOrMode;
}

// What the kinds read; every other attribute and mode is left out of the
// state, so a state set of traced state only (a Material) shares its parent's.
bool trackedAttribute(osg::StateAttribute::Type t) {
    using SA = osg::StateAttribute;
    switch (t) {
        case SA::PROGRAM:
        case SA::POLYGONMODE:
        case SA::CULLFACE:
        case SA::CLIPPLANE:
        case SA::DEPTH:
        case SA::COLORMASK:
        case SA::STENCIL:
        case SA::LINESTIPPLE:
        case SA::POLYGONSTIPPLE:
        case SA::LOGICOP:
        case SA::POINT:
        case SA::VIEWPORT:
        case SA::SCISSOR:
        case SA::CLIPCONTROL:
        case SA::VIEWPORTINDEXED:
        case SA::SCISSORINDEXED:
        case SA::DEPTHRANGEINDEXED:
        case SA::FRAME_BUFFER_OBJECT:
        case SA::LIGHT:
        case SA::VERTEXPROGRAM:
        case SA::FRAGMENTPROGRAM:
        case SA::FOG:
        case SA::PRIMITIVERESTARTINDEX:
            return true;
        default:
            return false;
    }
}

bool trackedMode(GLenum m) {
    switch (m) {
        case GL_CULL_FACE:
        case GL_DEPTH_TEST:
        case GL_BLEND:
        case GL_STENCIL_TEST:
        case GL_LINE_STIPPLE:
        case GL_POLYGON_STIPPLE:
        case GL_COLOR_LOGIC_OP:
        case GL_POINT_SPRITE_ARB:
        case GL_SCISSOR_TEST:
        case GL_FOG:
        case GL_PRIMITIVE_RESTART:
        case GL_VERTEX_PROGRAM_ARB:
        case GL_FRAGMENT_PROGRAM_ARB:
            return true;
        default:
            return (m >= GL_CLIP_PLANE0 && m < GL_CLIP_PLANE0 + 8) || (m >= GL_LIGHT0 && m < GL_LIGHT0 + 8);
    }
}

bool trackedTextureAttribute(osg::StateAttribute::Type t) {
    using SA = osg::StateAttribute;
    return t == SA::TEXTURE || t == SA::SAMPLER || t == SA::TEXENVFILTER;
}

bool trackedTextureMode(GLenum m) {
    return m == GL_TEXTURE_1D || m == GL_TEXTURE_3D || m == GL_TEXTURE_RECTANGLE;
}

/// Whether `ss` holds anything NotTracedState keeps.
bool touches(const osg::StateSet& ss) {
    if (ss.useRenderBinDetails()) return true;
    for (const auto& [key, pair] : ss.getAttributeList())
        if (trackedAttribute(key.first)) return true;
    for (const auto& [mode, value] : ss.getModeList())
        if (trackedMode(mode)) return true;
    for (const auto& unit : ss.getTextureAttributeList())
        for (const auto& [key, pair] : unit)
            if (trackedTextureAttribute(key.first)) return true;
    for (const auto& unit : ss.getTextureModeList())
        for (const auto& [mode, value] : unit)
            if (trackedTextureMode(mode)) return true;
    return false;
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
    const osg::Drawable* d = node.asDrawable();
    if (d && !d->asGeometry()) noteNotTraced(out, "drawable-not-geometry", path);
    if (const osg::Geometry* g = d ? d->asGeometry() : nullptr)
        if (const osg::Array* sc = g->getSecondaryColorArray(); sc && sc->getNumElements() > 0)
            noteNotTraced(out, "secondary-color", path);
    if (std::strcmp(lib, "osg") != 0) return;
    if (std::strcmp(cls, "TexGenNode") == 0) noteNotTraced(out, "texgen-node", path);
    if (std::strcmp(cls, "Projection") == 0) noteNotTraced(out, "projection-node", path);
    if (auto* at = dynamic_cast<const osg::AutoTransform*>(&node))
        if (at->getAutoRotateMode() != osg::AutoTransform::NO_ROTATION || at->getAutoScaleToScreen())
            noteNotTraced(out, "auto-transform", path);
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

std::shared_ptr<const NotTracedState> NotTracedState::viewerDefaults(bool headlight) {
    auto s = std::make_shared<NotTracedState>();
    osg::ref_ptr<osg::StateSet> defaults = new osg::StateSet;
    defaults->setMode(GL_DEPTH_TEST, osg::StateAttribute::ON);
    defaults->setMode(GL_LIGHT0, headlight ? osg::StateAttribute::ON : osg::StateAttribute::OFF);
    s->applyStateSet(*defaults);  // modes only: no attribute outlives `defaults`
    s->findKinds();
    return s;
}

std::shared_ptr<const NotTracedState> NotTracedState::inherit(const std::shared_ptr<const NotTracedState>& parent,
                                                              const osg::Node& node, unsigned planes) {
    const osg::StateSet* ss = node.getStateSet();
    const bool newPlanes = (planes & ~parent->m_clipNodePlanes) != 0;
    if (!newPlanes && (!ss || !touches(*ss))) return parent;
    auto s = std::make_shared<NotTracedState>(*parent);
    s->m_clipNodePlanes |= planes;
    if (ss) s->applyStateSet(*ss);
    s->findKinds();
    return s;
}

namespace {
template <class Slots>
auto slotAt(Slots& slots, uint64_t key) {
    return std::lower_bound(slots.begin(), slots.end(), key,
                            [](const std::pair<uint64_t, StateSlot>& e, uint64_t k) { return e.first < k; });
}
}  // namespace

const StateSlot* NotTracedState::find(uint64_t key) const {
    auto it = slotAt(m_slots, key);
    return it != m_slots.end() && it->first == key ? &it->second : nullptr;
}

void NotTracedState::applyStateSet(const osg::StateSet& ss) {
    auto slot = [&](uint64_t key) -> StateSlot& {
        auto it = slotAt(m_slots, key);
        if (it == m_slots.end() || it->first != key) it = m_slots.insert(it, {key, StateSlot{}});
        return it->second;
    };
    for (const auto& [key, pair] : ss.getAttributeList())
        if (trackedAttribute(key.first)) applyAttribute(slot(slotKey(kAttr, 0, key.second, key.first)), &pair);
    for (const auto& [mode, value] : ss.getModeList())
        if (trackedMode(mode)) applyMode(slot(slotKey(kMode, 0, 0, mode)), value);
    const auto& tal = ss.getTextureAttributeList();
    for (unsigned u = 0; u < tal.size(); ++u)
        for (const auto& [key, pair] : tal[u])
            if (trackedTextureAttribute(key.first)) {
                applyAttribute(slot(slotKey(kTexAttr, u, 0, key.first)), &pair);
                m_units = std::max(m_units, u + 1);
            }
    const auto& tml = ss.getTextureModeList();
    for (unsigned u = 0; u < tml.size(); ++u)
        for (const auto& [mode, value] : tml[u])
            if (trackedTextureMode(mode)) {
                applyMode(slot(slotKey(kTexMode, u, 0, mode)), value);
                m_units = std::max(m_units, u + 1);
            }
    // The bin as osgUtil::CullVisitor::pushStateSet picks it: a state set's
    // bin details count unless an enclosing one overrides them (and it is
    // not protected).
    const unsigned binMode = ss.getRenderBinMode();
    if (ss.useRenderBinDetails() && !ss.getBinName().empty() &&
        (m_binOverrides == 0 || (binMode & osg::StateSet::PROTECTED_RENDERBIN_DETAILS)))
        m_depthSortedBin = ss.getBinName() == "DepthSortedBin";
    if (binMode & osg::StateSet::OVERRIDE_RENDERBIN_DETAILS) ++m_binOverrides;
}

const osg::StateAttribute* NotTracedState::attribute(osg::StateAttribute::Type type, unsigned member) const {
    const StateSlot* s = find(slotKey(kAttr, 0, member, type));
    return s ? s->attr : nullptr;
}

const osg::StateAttribute* NotTracedState::textureAttribute(unsigned unit, osg::StateAttribute::Type type) const {
    const StateSlot* s = find(slotKey(kTexAttr, unit, 0, type));
    return s ? s->attr : nullptr;
}

bool NotTracedState::modeOn(GLenum mode) const {
    const StateSlot* s = find(slotKey(kMode, 0, 0, mode));
    return s && s->on;
}

bool NotTracedState::textureModeOn(unsigned unit, GLenum mode) const {
    const StateSlot* s = find(slotKey(kTexMode, unit, 0, mode));
    return s && s->on;
}

const osg::StateAttribute* NotTracedState::program() const {
    return attribute(osg::StateAttribute::PROGRAM);
}

/// The kinds of docs/rendering-model.md, section 22, as GL applies the
/// state: an attribute acts where it is in effect and, if it has a mode,
/// that mode is on in effect (GL's default is off for all of them).
void NotTracedState::findKinds() {
    using SA = osg::StateAttribute;
    m_kinds.clear();
    auto note = [&](const char* kind) { m_kinds.push_back(kind); };
    // A Program with no shaders is OSG's way to switch shading off beneath a
    // shaded parent (osg::Program::isFixedFunction: glUseProgram(0)).
    if (auto* p = dynamic_cast<const osg::Program*>(program()); p && !p->isFixedFunction()) note("glsl-program");
    if (auto* pm = dynamic_cast<const osg::PolygonMode*>(attribute(SA::POLYGONMODE))) {
        // A face culled is never drawn in any mode (GL's cull face is BACK).
        auto* cf = dynamic_cast<const osg::CullFace*>(attribute(SA::CULLFACE));
        const osg::CullFace::Mode culled = cf ? cf->getMode() : osg::CullFace::BACK;
        const bool culling = modeOn(GL_CULL_FACE);
        const bool frontCulled = culling && culled != osg::CullFace::BACK;
        const bool backCulled = culling && culled != osg::CullFace::FRONT;
        if ((pm->getMode(osg::PolygonMode::FRONT) != osg::PolygonMode::FILL && !frontCulled) ||
            (pm->getMode(osg::PolygonMode::BACK) != osg::PolygonMode::FILL && !backCulled))
            note("polygon-mode");
    }
    // Modes alone: GL's default plane (0, 0, 0, 0), stencil (ALWAYS),
    // stipples (solid), scissor box (the window) and logic op (COPY) change
    // nothing.
    bool clip = false;
    m_bareClipPlanes = 0;
    for (unsigned i = 0; i < 8; ++i)
        if (modeOn(GL_CLIP_PLANE0 + i)) {
            const bool plane = attribute(SA::CLIPPLANE, i) || (m_clipNodePlanes >> i & 1u);
            clip |= plane;
            if (!plane) m_bareClipPlanes |= 1u << i;
        }
    if (clip) note("clip-plane");
    bool target = false, sampler = false;
    for (unsigned u = 0; u < m_units; ++u) {
        const SA* tex = textureAttribute(u, SA::TEXTURE);
        const struct {
            const char* cls;
            GLenum mode;
        } fixedTargets[] = {
            {"Texture1D", GL_TEXTURE_1D}, {"Texture3D", GL_TEXTURE_3D}, {"TextureRectangle", GL_TEXTURE_RECTANGLE}};
        for (const auto& t : fixedTargets) target |= isClass(tex, t.cls) && textureModeOn(u, t.mode);
        sampler |= textureAttribute(u, SA::SAMPLER) != nullptr;
        if (auto* f = dynamic_cast<const osg::TexEnvFilter*>(textureAttribute(u, SA::TEXENVFILTER)))
            sampler |= f->getLodBias() != 0.f;
    }
    if (target) note("texture-target");
    if (sampler) note("texture-sampler");
    const bool depthTest = modeOn(GL_DEPTH_TEST);
    bool depth = !depthTest;
    if (auto* d = dynamic_cast<const osg::Depth*>(attribute(SA::DEPTH))) {
        // LEQUAL differs from LESS only between surfaces at equal depth,
        // where GL's choice is draw order and rounding, not the image's.
        depth |= d->getFunction() != osg::Depth::LESS && d->getFunction() != osg::Depth::LEQUAL;
        depth |= d->getZNear() != 0.0 || d->getZFar() != 1.0;
        // Writes off under blending in the depth-sorted transparent bin: GL
        // blends back to front, as the tracer does along the ray.
        depth |= !d->getWriteMask() && !(modeOn(GL_BLEND) && m_depthSortedBin);
    }
    if (depth) note("depth-state");
    if (auto* m = dynamic_cast<const osg::ColorMask*>(attribute(SA::COLORMASK)))
        if (!m->getRedMask() || !m->getGreenMask() || !m->getBlueMask() || !m->getAlphaMask()) note("color-mask");
    // A stencil test that always passes changes nothing drawn (what it
    // writes matters only to a later test, which is named where it is).
    bool stencil = false;
    if (auto* st = dynamic_cast<const osg::Stencil*>(attribute(SA::STENCIL)))
        stencil = st->getFunction() != osg::Stencil::ALWAYS;
    if (auto* st = dynamic_cast<const osg::StencilTwoSided*>(attribute(SA::STENCIL)))
        stencil = st->getFunction(osg::StencilTwoSided::FRONT) != osg::StencilTwoSided::ALWAYS ||
                  st->getFunction(osg::StencilTwoSided::BACK) != osg::StencilTwoSided::ALWAYS;
    if (stencil && modeOn(GL_STENCIL_TEST)) note("stencil");
    const auto* ls = dynamic_cast<const osg::LineStipple*>(attribute(SA::LINESTIPPLE));
    if ((ls && ls->getPattern() != 0xffff && modeOn(GL_LINE_STIPPLE)) ||
        (attribute(SA::POLYGONSTIPPLE) && modeOn(GL_POLYGON_STIPPLE)))
        note("stipple");
    if (auto* op = dynamic_cast<const osg::LogicOp*>(attribute(SA::LOGICOP)))
        if (op->getOpcode() != osg::LogicOp::COPY && modeOn(GL_COLOR_LOGIC_OP)) note("logic-op");
    bool points = modeOn(GL_POINT_SPRITE_ARB);
    if (auto* p = dynamic_cast<const osg::Point*>(attribute(SA::POINT)))
        points |= p->getDistanceAttenuation() != osg::Vec3(1, 0, 0);
    if (points) note("point-state");
    bool view = attribute(SA::VIEWPORT) || attribute(SA::CLIPCONTROL) || attribute(SA::FRAME_BUFFER_OBJECT) ||
                (attribute(SA::SCISSOR) && modeOn(GL_SCISSOR_TEST));
    bool light = false;
    for (const auto& [key, slot] : m_slots) {
        if ((key >> 60) != kAttr || !slot.attr) continue;
        const auto type = SA::Type(key & 0xffffffffu);
        const unsigned member = unsigned(key >> 32) & 0xffffu;
        view |= type == SA::VIEWPORTINDEXED || type == SA::SCISSORINDEXED || type == SA::DEPTHRANGEINDEXED;
        light |= type == SA::LIGHT && member < 8 && modeOn(GL_LIGHT0 + member);
    }
    if (view) note("view-state");
    if (light) note("light-state");
    if ((attribute(SA::VERTEXPROGRAM) && modeOn(GL_VERTEX_PROGRAM_ARB)) ||
        (attribute(SA::FRAGMENTPROGRAM) && modeOn(GL_FRAGMENT_PROGRAM_ARB)))
        note("arb-program");
    if (auto* fog = dynamic_cast<const osg::Fog*>(attribute(SA::FOG)))
        if (fog->getFogCoordinateSource() == osg::Fog::FOG_COORDINATE && modeOn(GL_FOG)) note("fog-coordinate");
    // GL's default restart index is 0: the mode alone cuts strips.
    if (modeOn(GL_PRIMITIVE_RESTART)) note("primitive-restart");
}

std::shared_ptr<const NotTracedState> inheritNotTraced(const std::shared_ptr<const NotTracedState>& parent,
                                                       const osg::Node& node, NotTracedWalk& walk) {
    // An osg::ClipNode's planes are positional state: the cull visitor
    // applies them for the whole stage, its own state set turns them on.
    unsigned planes = 0;
    if (auto* cn = dynamic_cast<const osg::ClipNode*>(&node))
        for (const auto& p : cn->getClipPlaneList())
            if (p.valid() && p->getClipPlaneNum() < 8) planes |= 1u << p->getClipPlaneNum();
    walk.stagePlanes |= planes;
    return NotTracedState::inherit(parent, node, planes);
}

void noteNotTracedState(std::vector<NotTraced>& out, NotTracedWalk& walk, const NotTracedState& state,
                        const osg::Drawable& drawable, const osg::NodePath& path) {
    if (state.bareClipPlanes()) walk.bare.push_back({nodePathString(path), state.bareClipPlanes()});
    if (state.kinds().empty()) return;
    auto& seen = walk.seen;
    std::string where;
    for (const char* kind : state.kinds()) {
        if (std::strcmp(kind, "glsl-program") == 0 && isTracedText(drawable) && drawable.getStateSet() &&
            state.program() == drawable.getStateSet()->getAttribute(osg::StateAttribute::PROGRAM))
            continue;
        if (where.empty()) where = nodePathString(path);
        if (seen.insert(std::string(kind) + '\n' + where).second) out.push_back({kind, where});
    }
}

void finishNotTraced(std::vector<NotTraced>& out, NotTracedWalk& walk) {
    for (auto& [where, planes] : walk.bare)
        if ((planes & walk.stagePlanes) && walk.seen.insert(std::string("clip-plane\n") + where).second)
            out.push_back({"clip-plane", where});
    walk.bare.clear();
}

}  // namespace specula

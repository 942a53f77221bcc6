#include "core/scene/not_traced.h"

#include <algorithm>
#include <cstring>
#include <osg/Drawable>
#include <osg/Program>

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
    if (const osg::StateSet* ss = node.getStateSet())
        if (ss->getAttribute(osg::StateAttribute::PROGRAM)) noteNotTraced(out, "glsl-program", path);
    const osg::Drawable* d = node.asDrawable();
    if (d && !d->asGeometry()) noteNotTraced(out, "drawable-not-geometry", path);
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

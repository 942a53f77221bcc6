#include "tests/not_traced_cases.h"

#include <osg/BlendFunc>
#include <osg/ClipNode>
#include <osg/ClipPlane>
#include <osg/ColorMask>
#include <osg/CullFace>
#include <osg/Depth>
#include <osg/Geode>
#include <osg/PolygonMode>
#include <osg/Program>
#include <osg/Stencil>

#include "tests/test_util.h"

namespace specula::test {

namespace {

using SA = osg::StateAttribute;
using Fill = std::function<void(osg::StateSet&)>;

/// The case's graph: a state set filled on each level that has a Fill;
/// `parent` may be a node of its own (a ClipNode).
osg::ref_ptr<osg::Node> chain(const Fill& parent, const Fill& child, const Fill& geode, const Fill& drawable,
                              osg::ref_ptr<osg::Group> parentNode = new osg::Group) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("root");
    parentNode->setName("parent");
    osg::ref_ptr<osg::Group> c = new osg::Group;
    c->setName("child");
    osg::ref_ptr<osg::Geometry> quad = makeQuad(-1, -1, 1, 1, 0);
    osg::ref_ptr<osg::Geode> g = geodeOf(quad.get(), "quad");
    if (parent) parent(*parentNode->getOrCreateStateSet());
    if (child) child(*c->getOrCreateStateSet());
    if (geode) geode(*g->getOrCreateStateSet());
    if (drawable) drawable(*quad->getOrCreateStateSet());
    c->addChild(g);
    parentNode->addChild(c);
    root->addChild(parentNode);
    return root;
}

// The plane x = 0: GL keeps the quad's right half.
Fill clipAttr(unsigned value) {
    return [value](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::ClipPlane(0, 1, 0, 0, 0), value); };
}
Fill clipMode(unsigned value) {
    return [value](osg::StateSet& ss) { ss.setMode(GL_CLIP_PLANE0, value); };
}
Fill polygonMode(osg::PolygonMode::Mode m, unsigned value = SA::ON) {
    return [m, value](osg::StateSet& ss) {
        ss.setAttribute(new osg::PolygonMode(osg::PolygonMode::FRONT_AND_BACK, m), value);
    };
}
Fill stencil(unsigned value) {
    return [value](osg::StateSet& ss) {
        osg::ref_ptr<osg::Stencil> st = new osg::Stencil;
        st->setFunction(osg::Stencil::EQUAL, 1, ~0u);
        ss.setAttributeAndModes(st.get(), value);
    };
}
Fill stencilMode(unsigned value) {
    return [value](osg::StateSet& ss) { ss.setMode(GL_STENCIL_TEST, value); };
}
// A fragment shader that discards everything (GL draws nothing of the
// quad), or an empty Program: OSG's fixed function (glUseProgram(0)).
Fill program(bool discarding, unsigned value = SA::ON) {
    return [discarding, value](osg::StateSet& ss) {
        osg::ref_ptr<osg::Program> p = new osg::Program;
        if (discarding) p->addShader(new osg::Shader(osg::Shader::FRAGMENT, "void main() { discard; }\n"));
        ss.setAttribute(p.get(), value);
    };
}
Fill colorMask(bool on, unsigned value = SA::ON) {
    return [on, value](osg::StateSet& ss) { ss.setAttribute(new osg::ColorMask(on, on, on, on), value); };
}

}  // namespace

const std::vector<InheritanceCase>& inheritanceCases() {
    const unsigned ON = SA::ON, OFF = SA::OFF, OVERRIDE = SA::OVERRIDE, PROTECTED = SA::PROTECTED;
    using PM = osg::PolygonMode;
    static const std::vector<InheritanceCase> cases = {
        // A mode: GL_CLIP_PLANE0 with its plane.
        {"clip: parent off, child on", "clip-plane", true, true,
         [=] { return chain(clipAttr(OFF), clipMode(ON), {}, {}); }},
        {"clip: parent on, child off", "clip-plane", false, true,
         [=] { return chain(clipAttr(ON), clipMode(OFF), {}, {}); }},
        {"clip: parent override off, child on", "clip-plane", false, true,
         [=] { return chain(clipAttr(OFF | OVERRIDE), clipAttr(ON), {}, {}); }},
        {"clip: parent override on, child off", "clip-plane", true, true,
         [=] { return chain(clipAttr(ON | OVERRIDE), clipMode(OFF), {}, {}); }},
        {"clip: protected child on beats the parent's override off", "clip-plane", true, true,
         [=] { return chain(clipAttr(OFF | OVERRIDE), clipMode(ON | PROTECTED), {}, {}); }},
        {"clip: geode off, drawable on", "clip-plane", true, true,
         [=] { return chain({}, {}, clipAttr(OFF), clipMode(ON)); }},
        {"clip: geode on, drawable off", "clip-plane", false, true,
         [=] { return chain({}, {}, clipAttr(ON), clipMode(OFF)); }},
        {"clip: the plane alone, its mode at GL's default (off)", "clip-plane", false, true,
         [=] {
             return chain([](osg::StateSet& ss) { ss.setAttribute(new osg::ClipPlane(0, 1, 0, 0, 0)); }, {}, {}, {});
         }},
        {"clip: a ClipNode", "clip-plane", true, true,
         [=] {
             osg::ref_ptr<osg::ClipNode> cn = new osg::ClipNode;
             cn->addClipPlane(new osg::ClipPlane(0, 1, 0, 0, 0));
             return chain({}, {}, {}, {}, cn.get());
         }},
        {"clip: a ClipNode, its plane switched off beneath", "clip-plane", false, true,
         [=] {
             osg::ref_ptr<osg::ClipNode> cn = new osg::ClipNode;
             cn->addClipPlane(new osg::ClipPlane(0, 1, 0, 0, 0));
             return chain({}, clipMode(OFF), {}, {}, cn.get());
         }},
        {"clip: a ClipNode in another branch, plane 0 turned on by the child", "clip-plane", true, true,
         [=] {
             // Its plane is positional state of the whole view; its own
             // small quad (outside the big one) switches the plane off.
             osg::ref_ptr<osg::Node> root = chain({}, clipMode(ON), {}, {});
             osg::ref_ptr<osg::ClipNode> cn = new osg::ClipNode;
             cn->setName("clipper");
             cn->addClipPlane(new osg::ClipPlane(0, 1, 0, 0, 0));
             osg::ref_ptr<osg::Geometry> small = makeQuad(1.1f, 0.5f, 1.3f, 0.7f, 0);
             small->getOrCreateStateSet()->setMode(GL_CLIP_PLANE0, SA::OFF);
             cn->addChild(geodeOf(small.get(), "small"));
             root->asGroup()->addChild(cn);
             return root;
         }},
        // An attribute: PolygonMode.
        {"polygon mode: parent fill, child line", "polygon-mode", true, true,
         [=] { return chain(polygonMode(PM::FILL), polygonMode(PM::LINE), {}, {}); }},
        {"polygon mode: parent line, child fill", "polygon-mode", false, true,
         [=] { return chain(polygonMode(PM::LINE), polygonMode(PM::FILL), {}, {}); }},
        {"polygon mode: parent override fill, child line", "polygon-mode", false, true,
         [=] { return chain(polygonMode(PM::FILL, ON | OVERRIDE), polygonMode(PM::LINE), {}, {}); }},
        {"polygon mode: parent override line, child fill", "polygon-mode", true, true,
         [=] { return chain(polygonMode(PM::LINE, ON | OVERRIDE), polygonMode(PM::FILL), {}, {}); }},
        {"polygon mode: protected child line beats the parent's override fill", "polygon-mode", true, true,
         [=] { return chain(polygonMode(PM::FILL, ON | OVERRIDE), polygonMode(PM::LINE, ON | PROTECTED), {}, {}); }},
        {"polygon mode: geode line, drawable fill", "polygon-mode", false, true,
         [=] { return chain({}, {}, polygonMode(PM::LINE), polygonMode(PM::FILL)); }},
        {"polygon mode: geode fill, drawable line", "polygon-mode", true, true,
         [=] { return chain({}, {}, polygonMode(PM::FILL), polygonMode(PM::LINE)); }},
        {"polygon mode: back faces in lines, culled by the child", "polygon-mode", false, true,
         [=] {
             return chain([](osg::StateSet& ss) { ss.setAttribute(new osg::PolygonMode(PM::BACK, PM::LINE)); },
                          [](osg::StateSet& ss) { ss.setMode(GL_CULL_FACE, SA::ON); }, {}, {});
         }},
        // An attribute without a mode: osg::Program, where one without shaders is fixed function.
        {"program: parent discarding, child an empty program", "glsl-program", false, true,
         [=] { return chain(program(true), program(false), {}, {}); }},
        {"program: parent an empty program, child discarding", "glsl-program", true, true,
         [=] { return chain(program(false), program(true), {}, {}); }},
        {"program: parent override discarding, drawable empty", "glsl-program", true, true,
         [=] { return chain(program(true, SA::ON | OVERRIDE), {}, {}, program(false)); }},
        {"program: protected empty drawable beats the parent's override", "glsl-program", false, true,
         [=] { return chain(program(true, SA::ON | OVERRIDE), {}, {}, program(false, SA::ON | PROTECTED)); }},
        // A mode with a test that always passes where GL has no stencil buffer: named only.
        {"stencil: parent off, child on", "stencil", true, false,
         [=] { return chain(stencil(OFF), stencilMode(ON), {}, {}); }},
        {"stencil: parent override off, child on", "stencil", false, false,
         [=] { return chain(stencil(OFF | OVERRIDE), stencil(ON), {}, {}); }},
        {"stencil: parent override on, geode off", "stencil", true, false,
         [=] { return chain(stencil(ON | OVERRIDE), {}, stencilMode(OFF), {}); }},
        {"stencil: protected drawable off beats the parent's override on", "stencil", false, false,
         [=] { return chain(stencil(ON | OVERRIDE), {}, {}, stencilMode(OFF | PROTECTED)); }},
        {"stencil: the attribute alone, its mode at GL's default (off)", "stencil", false, false,
         [=] {
             return chain(
                 [](osg::StateSet& ss) {
                     osg::ref_ptr<osg::Stencil> st = new osg::Stencil;
                     st->setFunction(osg::Stencil::EQUAL, 1, ~0u);
                     ss.setAttribute(st.get());
                 },
                 {}, {}, {});
         }},
        // An attribute that leaves the depth buffer as it is: named only.
        {"colour mask: parent off, child on", "color-mask", false, false,
         [=] { return chain(colorMask(false), colorMask(true), {}, {}); }},
        {"colour mask: parent override off, drawable on", "color-mask", true, false,
         [=] { return chain(colorMask(false, ON | OVERRIDE), {}, {}, colorMask(true)); }},
        {"colour mask: protected child off beats the parent's override on", "color-mask", true, false,
         [=] { return chain(colorMask(true, ON | OVERRIDE), colorMask(false, ON | PROTECTED), {}, {}); }},
        // The render bin as the cull visitor picks it: depth writes off are
        // harmless under blending in the depth-sorted bin.
        {"depth: blended in the transparent bin of the parent, writes off in the child", "depth-state", false, false,
         [=] {
             return chain(
                 [](osg::StateSet& ss) {
                     ss.setAttributeAndModes(new osg::BlendFunc);
                     ss.setRenderingHint(osg::StateSet::TRANSPARENT_BIN);
                 },
                 [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Depth(osg::Depth::LESS, 0, 1, false)); }, {},
                 {});
         }},
        {"depth: the parent overrides the bin, the child asks for the transparent one", "depth-state", true, false,
         [=] {
             return chain(
                 [](osg::StateSet& ss) {
                     ss.setRenderBinDetails(0, "RenderBin", osg::StateSet::OVERRIDE_RENDERBIN_DETAILS);
                 },
                 [](osg::StateSet& ss) {
                     ss.setAttributeAndModes(new osg::BlendFunc);
                     ss.setRenderingHint(osg::StateSet::TRANSPARENT_BIN);
                     ss.setAttributeAndModes(new osg::Depth(osg::Depth::LESS, 0, 1, false));
                 },
                 {}, {});
         }},
    };
    return cases;
}

}  // namespace specula::test

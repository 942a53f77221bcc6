#include "core/scene/extract_text.h"

#include <osg/AlphaFunc>
#include <osg/TexEnv>
#include <osgText/Text>

namespace specula {

namespace {

/// Reads the protected members OSG keeps the glyph representation in (the
/// texture coordinates and gradient colours have no public getter).
struct TextAccess : osgText::Text {
    static const osg::Vec2Array* texCoords(const osgText::Text& t) { return (t.*(&TextAccess::_texcoords)).get(); }
    static const osg::Vec4Array* colors(const osgText::Text& t) { return (t.*(&TextAccess::_colorCoords)).get(); }
    static osg::Vec3 offset(const osgText::Text& t) { return t.*(&TextAccess::_offset); }
    static bool glyphNormalized(const osgText::Text& t) { return t.*(&TextAccess::_glyphNormalized); }
};

const osgText::Text* asText(const osg::Drawable& d) {
    // FadeText (derived from Text) fades by occlusion in the cull traversal: not traced.
    auto* t = dynamic_cast<const osgText::Text*>(&d);
    return t && std::string(t->className()) == "Text" ? t : nullptr;
}

/// TextBase::computeMatrix with a State, for the render camera: the
/// screen-dependent branch (osgText 3.6.5, src/osgText/TextBase.cpp).
osg::Matrixd screenMatrix(const osgText::Text& t, const TextCamera& cam) {
    osg::Matrixd rotateToScreen = cam.modelView;
    rotateToScreen.setTrans(0, 0, 0);
    rotateToScreen = osg::Matrixd::inverse(rotateToScreen);
    const float ch = t.getCharacterHeight();
    osg::Matrixd m = osg::Matrixd::translate(-TextAccess::offset(t));
    m.postMultRotate(t.getRotation());
    if (t.getCharacterSizeMode() != osgText::TextBase::OBJECT_COORDS) {
        const osg::Matrixd toPixels = rotateToScreen * osg::Matrixd::translate(t.getPosition()) * cam.modelView *
                                      cam.projection * osg::Matrixd::scale(cam.width / 2, cam.height / 2, 1);
        const osg::Vec3d origin = osg::Vec3d(0, 0, 0) * toPixels;
        const double lx = (osg::Vec3d(1, 0, 0) * toPixels - origin).length();
        const double ly = (osg::Vec3d(0, 1, 0) * toPixels - origin).length();
        const double sx = lx > 0 ? 1 / lx : 1, sy = ly > 0 ? 1 / ly : 1;
        if (TextAccess::glyphNormalized(t)) m.postMultScale(osg::Vec3d(ch / t.getCharacterAspectRatio(), ch, ch));
        if (t.getCharacterSizeMode() == osgText::TextBase::SCREEN_COORDS) {
            m.postMultScale(osg::Vec3d(sx, sy, sx));
        } else {
            double pixelsTall = ch / sy;
            if (pixelsTall == 0) pixelsTall = 1;
            if (pixelsTall > t.getFontHeight()) {
                const double s = t.getFontHeight() / pixelsTall;
                m.postMultScale(osg::Vec3d(s, s, s));
            }
        }
    }
    if (t.getAutoRotateToScreen()) m.postMult(rotateToScreen);
    m.postMultTranslate(t.getPosition());
    return m;
}

}  // namespace

bool isTracedText(const osg::Drawable& d) {
    return asText(d) != nullptr;
}

const char* textOmission(const osg::Drawable& d) {
    const osgText::Text* t = asText(d);
    if (!t) return nullptr;
    if (t->getBackdropType() != osgText::Text::NONE) return "backdrop";
    if (t->getDrawMode() & ~unsigned(osgText::TextBase::TEXT)) return "decoration";
    return nullptr;
}

TextGeometry textGeometry(const osg::Drawable& d, const TextCamera& camera) {
    TextGeometry out;
    const osgText::Text* t = asText(d);
    if (!t || !(t->getDrawMode() & osgText::TextBase::TEXT)) return out;
    const osg::Vec3Array* coords = t->getCoords().get();
    const osg::Vec2Array* tcs = TextAccess::texCoords(*t);
    if (!coords || !tcs || coords->empty() || tcs->size() < coords->size()) return out;
    const bool screen = t->getCharacterSizeMode() != osgText::TextBase::OBJECT_COORDS || t->getAutoRotateToScreen();
    if (screen) {
        out.matrix = screenMatrix(*t, camera);
    } else {
        osg::Matrix m;
        t->computeMatrix(m, nullptr);
        out.matrix = m;
    }

    // drawImplementation: one colour for SOLID, else the gradient's per-vertex colours.
    const osg::Vec4Array* gradient = TextAccess::colors(*t);
    osg::ref_ptr<osg::Vec4Array> colors;
    if (t->getColorGradientMode() != osgText::Text::SOLID && gradient && gradient->size() >= coords->size())
        colors = new osg::Vec4Array(gradient->begin(), gradient->end());
    else
        colors = new osg::Vec4Array(1, &t->getColor());
    colors->setBinding(colors->size() == 1 ? osg::Array::BIND_OVERALL : osg::Array::BIND_PER_VERTEX);

    for (const auto& [texture, quads] : t->getTextureGlyphQuadMap()) {
        if (!texture.valid() || !quads._primitives.valid() || quads._primitives->getNumIndices() == 0) continue;
        osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
        g->setVertexArray(new osg::Vec3Array(coords->begin(), coords->end()));
        g->setTexCoordArray(0, new osg::Vec2Array(tcs->begin(), tcs->end()), osg::Array::BIND_PER_VERTEX);
        g->setColorArray(colors.get(), colors->getBinding());
        static const osg::Vec3 up(0, 0, 1);
        g->setNormalArray(new osg::Vec3Array(1, &up), osg::Array::BIND_OVERALL);  // state.Normal
        osg::ref_ptr<osg::DrawElementsUInt> tris = new osg::DrawElementsUInt(GL_TRIANGLES);
        for (unsigned i = 0; i < quads._primitives->getNumIndices(); ++i) tris->push_back(quads._primitives->index(i));
        g->addPrimitiveSet(tris.get());

        // The text shader (osgText/shaders/text_frag.cpp, no backdrop)
        // outputs (colour.rgb, colour.a * glyph alpha) and discards alpha 0:
        // TexEnv MODULATE on an ALPHA texture and AlphaFunc GREATER 0. It
        // reads no light, fog or TexEnv, so these win over inherited
        // overrides; blending (GL_BLEND, which the text's state set turns on,
        // and the BlendFunc in effect) and culling are GL's, inherited.
        osg::StateSet* ss = g->getOrCreateStateSet();
        const unsigned on = osg::StateAttribute::ON | osg::StateAttribute::PROTECTED;
        const unsigned off = osg::StateAttribute::OFF | osg::StateAttribute::PROTECTED;
        ss->setTextureAttributeAndModes(0, const_cast<osgText::GlyphTexture*>(texture.get()), on);
        ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::MODULATE), on);
        ss->setAttributeAndModes(new osg::AlphaFunc(osg::AlphaFunc::GREATER, 0.f), on);
        ss->setMode(GL_LIGHTING, off);
        ss->setMode(GL_FOG, off);
        out.parts.push_back(g);
    }
    return out;
}

}  // namespace specula

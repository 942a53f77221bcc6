#include "core/scene/extract_raster.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <osg/AlphaFunc>
#include <osg/BlendColor>
#include <osg/BlendEquation>
#include <osg/BlendFunc>
#include <osg/CullFace>
#include <osg/Fog>
#include <osg/FrontFace>
#include <osg/ShadeModel>

namespace specula {

namespace {

BlendFactor toFactor(GLenum f, BlendFactor fallback) {
    switch (f) {
        case GL_ZERO:
            return BlendFactor::Zero;
        case GL_ONE:
            return BlendFactor::One;
        case GL_SRC_COLOR:
            return BlendFactor::SrcColor;
        case GL_ONE_MINUS_SRC_COLOR:
            return BlendFactor::OneMinusSrcColor;
        case GL_DST_COLOR:
            return BlendFactor::DstColor;
        case GL_ONE_MINUS_DST_COLOR:
            return BlendFactor::OneMinusDstColor;
        case GL_SRC_ALPHA:
            return BlendFactor::SrcAlpha;
        case GL_ONE_MINUS_SRC_ALPHA:
            return BlendFactor::OneMinusSrcAlpha;
        case GL_DST_ALPHA:
            return BlendFactor::DstAlpha;
        case GL_ONE_MINUS_DST_ALPHA:
            return BlendFactor::OneMinusDstAlpha;
        case GL_CONSTANT_COLOR:
            return BlendFactor::ConstantColor;
        case GL_ONE_MINUS_CONSTANT_COLOR:
            return BlendFactor::OneMinusConstantColor;
        case GL_CONSTANT_ALPHA:
            return BlendFactor::ConstantAlpha;
        case GL_ONE_MINUS_CONSTANT_ALPHA:
            return BlendFactor::OneMinusConstantAlpha;
        case GL_SRC_ALPHA_SATURATE:
            return BlendFactor::SrcAlphaSaturate;
        default:
            return fallback;  // an invalid enum: GL keeps its previous (here the default) factor
    }
}

BlendEquation toEquation(GLenum e) {
    switch (e) {
        case GL_FUNC_SUBTRACT:
            return BlendEquation::Subtract;
        case GL_FUNC_REVERSE_SUBTRACT:
            return BlendEquation::ReverseSubtract;
        case GL_MIN:
            return BlendEquation::Min;
        case GL_MAX:
            return BlendEquation::Max;
        default:
            return BlendEquation::Add;
    }
}

AlphaCompare toCompare(GLenum f) {
    switch (f) {
        case GL_NEVER:
            return AlphaCompare::Never;
        case GL_LESS:
            return AlphaCompare::Less;
        case GL_EQUAL:
            return AlphaCompare::Equal;
        case GL_LEQUAL:
            return AlphaCompare::LEqual;
        case GL_GREATER:
            return AlphaCompare::Greater;
        case GL_NOTEQUAL:
            return AlphaCompare::NotEqual;
        case GL_GEQUAL:
            return AlphaCompare::GEqual;
        default:
            return AlphaCompare::Always;
    }
}

float clamp01(float v) {
    return std::isfinite(v) ? std::fmin(std::fmax(v, 0.f), 1.f) : 0.f;
}

Vec4 clamp01(const osg::Vec4& c) {
    return {clamp01(c.r()), clamp01(c.g()), clamp01(c.b()), clamp01(c.a())};
}

/// True when the test passes for every alpha in [lo, hi].
bool passesRange(const AlphaTest& t, float lo, float hi) {
    switch (t.func) {
        case AlphaCompare::Less:
        case AlphaCompare::LEqual:
            return t.passes(hi);
        case AlphaCompare::Greater:
        case AlphaCompare::GEqual:
            return t.passes(lo);
        case AlphaCompare::Equal:
            return lo == hi && t.passes(lo);
        case AlphaCompare::NotEqual:
            return !(lo <= t.ref && t.ref <= hi);
        case AlphaCompare::Never:
            return false;
        case AlphaCompare::Always:
            return true;
    }
    return false;
}

/// The texture environment's alpha (GL 2.1 tables 3.22-3.23; the same
/// table as applyTexEnv in core/render/texture_sampling.cpp), clamped.
float texEnvAlpha(TexEnvMode mode, BaseFormat base, float af, float at, float ac) {
    const bool hasAlpha = base == BaseFormat::Alpha || base == BaseFormat::LuminanceAlpha ||
                          base == BaseFormat::Intensity || base == BaseFormat::RGBA;
    if (!hasAlpha) return af;
    switch (mode) {
        case TexEnvMode::Replace:
            return at;
        case TexEnvMode::Decal:
            return af;
        case TexEnvMode::Blend:
            return base == BaseFormat::Intensity ? af * (1.f - at) + ac * at : af * at;
        case TexEnvMode::Add:
            return base == BaseFormat::Intensity ? std::min(af + at, 1.f) : af * at;
        case TexEnvMode::Modulate:
            return af * at;
    }
    return af;
}

struct ProvokingFunctor : osg::PrimitiveIndexFunctor {
    std::vector<unsigned>* out = nullptr;
    void setVertexArray(unsigned, const osg::Vec2*) override {}
    void setVertexArray(unsigned, const osg::Vec3*) override {}
    void setVertexArray(unsigned, const osg::Vec4*) override {}
    void setVertexArray(unsigned, const osg::Vec2d*) override {}
    void setVertexArray(unsigned, const osg::Vec3d*) override {}
    void setVertexArray(unsigned, const osg::Vec4d*) override {}
    // The loops of osg::TriangleIndexFunctor, one provoking vertex per triangle it makes.
    template <class Index>
    void emit(GLenum mode, GLsizei count, Index idx) {
        switch (mode) {
            case GL_TRIANGLES:
                for (GLsizei i = 2; i < count; i += 3) out->push_back(idx(i));
                break;
            case GL_TRIANGLE_STRIP:
                for (GLsizei i = 2; i < count; ++i) out->push_back(idx(i));
                break;
            case GL_QUADS:
                for (GLsizei i = 3; i < count; i += 4) out->insert(out->end(), 2, idx(i));
                break;
            case GL_QUAD_STRIP:
                for (GLsizei i = 3; i < count; i += 2) out->insert(out->end(), 2, idx(i));
                break;
            case GL_TRIANGLE_FAN:
                for (GLsizei i = 2; i < count; ++i) out->push_back(idx(i));
                break;
            case GL_POLYGON:
                for (GLsizei i = 2; i < count; ++i) out->push_back(idx(0));
                break;
            default:
                break;
        }
    }
    void drawArrays(GLenum mode, GLint first, GLsizei count) override {
        emit(mode, count, [first](GLsizei i) { return unsigned(first + i); });
    }
    void drawElements(GLenum mode, GLsizei count, const GLubyte* p) override {
        if (p) emit(mode, count, [p](GLsizei i) { return unsigned(p[i]); });
    }
    void drawElements(GLenum mode, GLsizei count, const GLushort* p) override {
        if (p) emit(mode, count, [p](GLsizei i) { return unsigned(p[i]); });
    }
    void drawElements(GLenum mode, GLsizei count, const GLuint* p) override {
        if (p) emit(mode, count, [p](GLsizei i) { return unsigned(p[i]); });
    }
};

}  // namespace

void readRasterState(const RasterSlots& s, Material& m) {
    m.blend.enabled = s.blend;
    if (s.blend) {
        if (auto* bf = dynamic_cast<const osg::BlendFunc*>(s.blendFunc)) {
            m.blend.srcRGB = toFactor(bf->getSource(), BlendFactor::One);
            m.blend.dstRGB = toFactor(bf->getDestination(), BlendFactor::Zero);
            m.blend.srcAlpha = toFactor(bf->getSourceAlpha(), BlendFactor::One);
            m.blend.dstAlpha = toFactor(bf->getDestinationAlpha(), BlendFactor::Zero);
        }
        if (auto* be = dynamic_cast<const osg::BlendEquation*>(s.blendEquation)) {
            m.blend.eqRGB = toEquation(be->getEquationRGB());
            m.blend.eqAlpha = toEquation(be->getEquationAlpha());
        }
        if (auto* bc = dynamic_cast<const osg::BlendColor*>(s.blendColor))
            m.blend.color = clamp01(bc->getConstantColor());
    }
    m.alphaTest.enabled = s.alphaTest;
    if (s.alphaTest) {
        // GL's default AlphaFunc is ALWAYS 0: an enabled test without one passes everything.
        if (auto* af = dynamic_cast<const osg::AlphaFunc*>(s.alphaFunc)) {
            m.alphaTest.func = toCompare(af->getFunction());
            m.alphaTest.ref = clamp01(af->getReferenceValue());
        }
    }
    if (s.culling) {
        auto* cf = dynamic_cast<const osg::CullFace*>(s.cullFace);
        const GLenum mode = cf ? GLenum(cf->getMode()) : GLenum(GL_BACK);  // GL's default is BACK
        m.cull = mode == GL_FRONT            ? CullMode::Front
                 : mode == GL_FRONT_AND_BACK ? CullMode::FrontAndBack
                                             : CullMode::Back;
    }
    if (auto* ff = dynamic_cast<const osg::FrontFace*>(s.frontFace))
        m.frontFaceCW = ff->getMode() == osg::FrontFace::CLOCKWISE;
    if (auto* sm = dynamic_cast<const osg::ShadeModel*>(s.shadeModel)) m.flat = sm->getMode() == osg::ShadeModel::FLAT;
    m.fog.enabled = s.fogOn;
    if (s.fogOn) {
        if (auto* fog = dynamic_cast<const osg::Fog*>(s.fog)) {
            const GLenum mode = GLenum(fog->getMode());
            m.fog.mode = mode == GL_LINEAR ? FogMode::Linear : mode == GL_EXP2 ? FogMode::Exp2 : FogMode::Exp;
            m.fog.density = std::isfinite(fog->getDensity()) ? std::fmax(fog->getDensity(), 0.f) : 0.f;
            m.fog.start = std::isfinite(fog->getStart()) ? fog->getStart() : 0.f;
            m.fog.end = std::isfinite(fog->getEnd()) ? fog->getEnd() : 1.f;
            const Vec4 c = clamp01(fog->getColor());
            m.fog.color = c.xyz();
        }
    }
}

std::string rasterKey(const Material& m) {
    std::string k;
    auto put = [&](const void* p, size_t n) { k.append(static_cast<const char*>(p), n); };
    auto putF = [&](float f) { put(&f, sizeof f); };
    const int ints[] = {m.blend.enabled,       int(m.blend.srcRGB), int(m.blend.dstRGB),  int(m.blend.srcAlpha),
                        int(m.blend.dstAlpha), int(m.blend.eqRGB),  int(m.blend.eqAlpha), m.alphaTest.enabled,
                        int(m.alphaTest.func), int(m.cull),         m.frontFaceCW,        m.flat,
                        m.fog.enabled,         int(m.fog.mode)};
    put(ints, sizeof ints);
    for (float f : {m.blend.color.x, m.blend.color.y, m.blend.color.z, m.blend.color.w, m.alphaTest.ref, m.fog.density,
                    m.fog.start, m.fog.end, m.fog.color.x, m.fog.color.y, m.fog.color.z})
        putF(f);
    return k;
}

void provokingVertices(const osg::PrimitiveSet& set, std::vector<unsigned>& out) {
    ProvokingFunctor f;
    f.out = &out;
    set.accept(f);
}

void finishRasterState(RenderScene& scene) {
    // The range of each material's fragment alpha before the TexEnv:
    // diffuse alpha, or the vertex colours' where they replace it.
    const size_t nm = scene.materials.size();
    std::vector<float> lo(nm, 2.f), hi(nm, -1.f);
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
        const uint32_t mi = scene.triangleMaterial[t];
        const Material& m = scene.materials[mi];
        if (!m.alphaTest.enabled) continue;
        const bool fromColor =
            !m.lighting || m.colorMode == ColorMode::Diffuse || m.colorMode == ColorMode::AmbientAndDiffuse;
        if (!fromColor) continue;
        for (uint32_t v : scene.triangles[t]) {
            const float a = clamp01(m.flat && t < scene.flatColors.size() ? scene.flatColors[t].w : scene.colors[v].w);
            lo[mi] = std::fmin(lo[mi], a);
            hi[mi] = std::fmax(hi[mi], a);
        }
    }
    for (size_t mi = 0; mi < nm; ++mi) {
        Material& m = scene.materials[mi];
        if (!m.alphaTest.enabled) continue;
        if (m.unitCount) continue;  // alpha after several units and combiners: tested per hit
        const bool fromColor =
            !m.lighting || m.colorMode == ColorMode::Diffuse || m.colorMode == ColorMode::AmbientAndDiffuse;
        float aLo = lo[mi], aHi = hi[mi];
        if (!fromColor) {
            aLo = clamp01(std::fmin(m.front.diffuse.w, m.back.diffuse.w));
            aHi = clamp01(std::fmax(m.front.diffuse.w, m.back.diffuse.w));
        }
        if (aLo > aHi) continue;  // no triangles
        if (m.texture >= 0) {
            const Texture& tex = scene.textures[size_t(m.texture)];
            float tLo = 1.f, tHi = 0.f;
            for (int l = 0; l < tex.levelCount(); ++l)
                for (const Vec4& texel : tex.level(l).texels) {
                    tLo = std::fmin(tLo, texel.w);
                    tHi = std::fmax(tHi, texel.w);
                }
            if (tex.wrapS == Wrap::Clamp || tex.wrapS == Wrap::ClampToBorder || tex.wrapT == Wrap::Clamp ||
                tex.wrapT == Wrap::ClampToBorder) {
                tLo = std::fmin(tLo, tex.borderColor.w);
                tHi = std::fmax(tHi, tex.borderColor.w);
            }
            if (tLo > tHi) tLo = tHi = 1.f;
            // Every TexEnv alpha is bilinear in (Af, At): its extremes lie at the corners.
            float rLo = 2.f, rHi = -1.f;
            for (float af : {aLo, aHi})
                for (float at : {tLo, tHi}) {
                    const float r = clamp01(texEnvAlpha(m.texEnv, tex.baseFormat, af, at, m.texEnvColor.w));
                    rLo = std::fmin(rLo, r);
                    rHi = std::fmax(rHi, r);
                }
            aLo = rLo;
            aHi = rHi;
        }
        if (passesRange(m.alphaTest, aLo, aHi)) m.alphaTest.enabled = false;
    }
    SceneFeatures& f = scene.features;
    for (const Material& m : scene.materials) {
        f.blending |= m.blend.enabled;
        f.alphaTest |= m.alphaTest.enabled;
        f.faceCulling |= m.cull != CullMode::None;
        f.flatShading |= m.flat;
        f.fog |= m.fog.enabled;
    }
}

}  // namespace specula

#include "tests/fuzz/scene_builder.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <osg/AlphaFunc>
#include <osg/AnimationPath>
#include <osg/Billboard>
#include <osg/BlendColor>
#include <osg/BlendEquation>
#include <osg/BlendFunc>
#include <osg/CullFace>
#include <osg/Fog>
#include <osg/FrameStamp>
#include <osg/FrontFace>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/LOD>
#include <osg/LightModel>
#include <osg/LightSource>
#include <osg/LineWidth>
#include <osg/Material>
#include <osg/MatrixTransform>
#include <osg/NodeCallback>
#include <osg/Point>
#include <osg/PositionAttitudeTransform>
#include <osg/Program>
#include <osg/Sequence>
#include <osg/ShadeModel>
#include <osg/Switch>
#include <osg/TexEnv>
#include <osg/TexEnvCombine>
#include <osg/TexGen>
#include <osg/TexMat>
#include <osg/Texture2D>
#include <osg/TextureCubeMap>
#include <osgText/Text>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/base/thread_pool.h"
#include "core/render/renderer.h"

namespace specula::fuzz {

namespace {

// OSG's setters take a raw pointer and, for a value with INHERIT, drop the
// attribute without ever holding a reference to it: each call holds one
// here, so an attribute nothing keeps is freed, not leaked.
void setAttrModes(osg::StateSet& ss, osg::StateAttribute* a, unsigned v) {
    osg::ref_ptr<osg::StateAttribute> keep = a;
    ss.setAttributeAndModes(a, v);
}
void setAttr(osg::StateSet& ss, osg::StateAttribute* a, unsigned v) {
    osg::ref_ptr<osg::StateAttribute> keep = a;
    ss.setAttribute(a, v);
}
void setTexAttrModes(osg::StateSet& ss, unsigned unit, osg::StateAttribute* a, unsigned v) {
    osg::ref_ptr<osg::StateAttribute> keep = a;
    ss.setTextureAttributeAndModes(unit, a, v);
}
void setTexAttr(osg::StateSet& ss, unsigned unit, osg::StateAttribute* a, unsigned v) {
    osg::ref_ptr<osg::StateAttribute> keep = a;
    ss.setTextureAttribute(unit, a, v);
}

// buildScene's node makers: 0-15 (see its switch).
constexpr unsigned kNodeKinds = 16;

/// Reads the fuzz bytes; past the end every read is 0, so any input builds a graph.
class Bytes {
public:
    Bytes(const uint8_t* p, size_t n) : m_p(p), m_n(n) {}
    uint8_t u8() { return m_i < m_n ? m_p[m_i++] : 0; }
    uint32_t u32() {
        uint32_t v = 0;
        for (int k = 0; k < 4; ++k) v = v << 8 | u8();
        return v;
    }
    bool flag() { return u8() & 1; }
    /// Mostly small values, often the special ones extraction must survive.
    float f() {
        static const float kSpecial[] = {0.f,
                                         -0.f,
                                         1.f,
                                         -1.f,
                                         0.5f,
                                         std::numeric_limits<float>::quiet_NaN(),
                                         std::numeric_limits<float>::infinity(),
                                         -std::numeric_limits<float>::infinity(),
                                         1e30f,
                                         -1e30f,
                                         1e-30f,
                                         1e-45f,
                                         3.4e38f,
                                         128.f,
                                         1e7f,
                                         255.f};
        const uint8_t k = u8();
        if (k < (m_tame ? 8 : 96)) return kSpecial[k % 16];
        if (k < 240) return (float(u8()) - 128.f) / 16.f;  // -8 .. 8
        uint32_t bits = u32();
        float v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
    }
    osg::Vec2 v2() { return {f(), f()}; }
    osg::Vec3 v3() { return {f(), f(), f()}; }
    osg::Vec4 v4() { return {f(), f(), f(), f()}; }
    bool done() const { return m_i >= m_n; }
    /// Vertex positions: special values rarely, so most graphs get past
    /// the finiteness checks to the state handling behind them.
    void tame(bool on) { m_tame = on; }
    /// Where the makers count what they built (FuzzScene::attributesMade, nodesMade).
    FuzzScene* made = nullptr;

private:
    const uint8_t* m_p;
    size_t m_n, m_i = 0;
    bool m_tame = false;
};

unsigned stateValue(Bytes& b) {
    unsigned v = b.flag() ? osg::StateAttribute::ON : osg::StateAttribute::OFF;
    const uint8_t k = b.u8();
    if (k & 2) v |= osg::StateAttribute::OVERRIDE;
    if (k & 4) v |= osg::StateAttribute::PROTECTED;
    if ((k & 0x38) == 0x38) v |= osg::StateAttribute::INHERIT;
    return v;
}

unsigned unit(Bytes& b) {
    const uint8_t k = b.u8();
    return k < 200 ? 0 : k % 4;
}

osg::ref_ptr<osg::Image> tinyImage(Bytes& b) {
    static const GLenum kFormats[] = {GL_RGB,   GL_RGBA, GL_LUMINANCE, GL_LUMINANCE_ALPHA,
                                      GL_ALPHA, GL_BGR,  GL_BGRA,      GL_RED};
    static const GLenum kTypes[] = {GL_UNSIGNED_BYTE, GL_FLOAT, GL_UNSIGNED_SHORT, GL_BYTE};
    osg::ref_ptr<osg::Image> img = new osg::Image;
    const int s = 1 + b.u8() % 5, t = 1 + b.u8() % 5;
    img->allocateImage(s, t, 1, kFormats[b.u8() % 8], kTypes[b.u8() % 4]);
    unsigned char* d = img->data();
    const unsigned size = img->getTotalSizeInBytes();
    const bool floats = img->getDataType() == GL_FLOAT;
    for (unsigned i = 0; i < size; i += floats ? 4 : 1) {
        if (floats) {
            float v = b.f();
            std::memcpy(d + i, &v, 4);
        } else {
            d[i] = b.u8();
        }
    }
    return img;
}

void texture2D(Bytes& b, osg::StateSet& ss) {
    osg::ref_ptr<osg::Texture2D> t = new osg::Texture2D(tinyImage(b).get());
    static const osg::Texture::WrapMode kWrap[] = {osg::Texture::CLAMP, osg::Texture::CLAMP_TO_EDGE,
                                                   osg::Texture::CLAMP_TO_BORDER, osg::Texture::REPEAT,
                                                   osg::Texture::MIRROR};
    static const osg::Texture::FilterMode kFilter[] = {osg::Texture::LINEAR,
                                                       osg::Texture::NEAREST,
                                                       osg::Texture::LINEAR_MIPMAP_LINEAR,
                                                       osg::Texture::NEAREST_MIPMAP_NEAREST,
                                                       osg::Texture::LINEAR_MIPMAP_NEAREST,
                                                       osg::Texture::NEAREST_MIPMAP_LINEAR};
    t->setWrap(osg::Texture::WRAP_S, kWrap[b.u8() % 5]);
    t->setWrap(osg::Texture::WRAP_T, kWrap[b.u8() % 5]);
    t->setFilter(osg::Texture::MIN_FILTER, kFilter[b.u8() % 6]);
    t->setFilter(osg::Texture::MAG_FILTER, kFilter[b.u8() % 2]);
    t->setBorderColor(osg::Vec4d(b.v4()));
    t->setLODBias(b.f());
    t->setMinLOD(b.f());
    t->setMaxLOD(b.f());
    t->setResizeNonPowerOfTwoHint(b.flag());
    setTexAttrModes(ss, unit(b), t.get(), stateValue(b));
}

GLenum blendFactor(Bytes& b) {
    static const GLenum kFactors[] = {GL_ZERO,
                                      GL_ONE,
                                      GL_SRC_COLOR,
                                      GL_ONE_MINUS_SRC_COLOR,
                                      GL_SRC_ALPHA,
                                      GL_ONE_MINUS_SRC_ALPHA,
                                      GL_DST_ALPHA,
                                      GL_ONE_MINUS_DST_ALPHA,
                                      GL_DST_COLOR,
                                      GL_ONE_MINUS_DST_COLOR,
                                      GL_SRC_ALPHA_SATURATE,
                                      GL_CONSTANT_COLOR,
                                      GL_ONE_MINUS_CONSTANT_COLOR,
                                      GL_CONSTANT_ALPHA,
                                      GL_ONE_MINUS_CONSTANT_ALPHA};
    const uint8_t k = b.u8();
    return k < 250 ? kFactors[k % 15] : GLenum(b.u32());  // sometimes no factor at all
}

const osg::TexGen::Mode kTexGenModes[] = {osg::TexGen::OBJECT_LINEAR, osg::TexGen::EYE_LINEAR, osg::TexGen::SPHERE_MAP,
                                          osg::TexGen::NORMAL_MAP, osg::TexGen::REFLECTION_MAP};
const GLint kOperands[] = {GL_SRC_COLOR, GL_ONE_MINUS_SRC_COLOR, GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA};

GLint combineFunc(Bytes& b) {
    static const GLint kCombine[] = {GL_REPLACE,     GL_MODULATE, GL_ADD,      GL_ADD_SIGNED,
                                     GL_INTERPOLATE, GL_SUBTRACT, GL_DOT3_RGB, GL_DOT3_RGBA};
    const uint8_t k = b.u8();
    return k < 250 ? kCombine[k % 8] : GLint(b.u32());
}

GLint combineSource(Bytes& b) {
    static const GLint kSource[] = {GL_TEXTURE, GL_CONSTANT, GL_PRIMARY_COLOR, GL_PREVIOUS};
    const uint8_t k = b.u8();
    if (k < 160) return kSource[k % 4];
    if (k < 250) return GL_TEXTURE0 + k % 8;  // any unit, set or not
    return GLint(b.u32());
}

// The state attribute table: one line (a function) per attribute or mode.
// A new attribute extraction learns is one more entry here.
using Maker = void (*)(Bytes&, osg::StateSet&);
const Maker kAttributes[] = {
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::Material> m = new osg::Material;
        m->setColorMode(osg::Material::ColorMode(GL_AMBIENT + b.u8() % 6));
        if (b.flag()) m->setColorMode(osg::Material::AMBIENT_AND_DIFFUSE);
        if (b.flag()) m->setColorMode(osg::Material::OFF);
        for (auto face : {osg::Material::FRONT, osg::Material::BACK}) {
            m->setAmbient(face, b.v4());
            m->setDiffuse(face, b.v4());
            m->setSpecular(face, b.v4());
            m->setEmission(face, b.v4());
            m->setShininess(face, b.f());
        }
        setAttr(ss, m.get(), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::LightModel> lm = new osg::LightModel;
        lm->setAmbientIntensity(b.v4());
        lm->setTwoSided(b.flag());
        lm->setLocalViewer(b.flag());
        lm->setColorControl(b.flag() ? osg::LightModel::SEPARATE_SPECULAR_COLOR : osg::LightModel::SINGLE_COLOR);
        setAttr(ss, lm.get(), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) { ss.setMode(GL_LIGHTING, stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) { ss.setMode(GL_LIGHT0 + b.u8() % 9, stateValue(b)); },
    texture2D,
    [](Bytes& b, osg::StateSet& ss) { ss.setTextureMode(unit(b), GL_TEXTURE_2D, stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) {
        static const osg::TexEnv::Mode kModes[] = {osg::TexEnv::DECAL, osg::TexEnv::MODULATE, osg::TexEnv::BLEND,
                                                   osg::TexEnv::REPLACE, osg::TexEnv::ADD};
        osg::ref_ptr<osg::TexEnv> te = new osg::TexEnv(kModes[b.u8() % 5]);
        te->setColor(b.v4());
        setTexAttr(ss, unit(b), te.get(), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        static const osg::CullFace::Mode kModes[] = {osg::CullFace::FRONT, osg::CullFace::BACK,
                                                     osg::CullFace::FRONT_AND_BACK};
        setAttrModes(ss, new osg::CullFace(kModes[b.u8() % 3]), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        setAttr(ss, new osg::FrontFace(b.flag() ? osg::FrontFace::CLOCKWISE : osg::FrontFace::COUNTER_CLOCKWISE),
                stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) { setAttrModes(ss, new osg::Point(b.f()), stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) { setAttrModes(ss, new osg::LineWidth(b.f()), stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) { ss.setMode(GL_POINT_SMOOTH, stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) { ss.setMode(GL_LINE_SMOOTH, stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) { setAttr(ss, new osg::Program, stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) {
        setAttrModes(ss, new osg::BlendFunc(GL_ZERO + b.u8() % 2, GL_SRC_COLOR + b.u8() % 9), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) { setAttr(ss, new osg::BlendColor(b.v4()), stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) {
        static const osg::BlendEquation::Equation kEq[] = {
            osg::BlendEquation::FUNC_ADD, osg::BlendEquation::FUNC_SUBTRACT, osg::BlendEquation::FUNC_REVERSE_SUBTRACT,
            osg::BlendEquation::RGBA_MIN, osg::BlendEquation::RGBA_MAX};
        setAttr(ss, new osg::BlendEquation(kEq[b.u8() % 5]), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        setAttrModes(ss, new osg::AlphaFunc(osg::AlphaFunc::ComparisonFunction(GL_NEVER + b.u8() % 8), b.f()),
                     stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::Fog> fog = new osg::Fog;
        static const osg::Fog::Mode kModes[] = {osg::Fog::LINEAR, osg::Fog::EXP, osg::Fog::EXP2};
        fog->setMode(kModes[b.u8() % 3]);
        fog->setDensity(b.f());
        fog->setStart(b.f());
        fog->setEnd(b.f());
        fog->setColor(b.v4());
        setAttrModes(ss, fog.get(), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        setAttr(ss, new osg::ShadeModel(b.flag() ? osg::ShadeModel::FLAT : osg::ShadeModel::SMOOTH), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
        static const osg::TexGen::Mode kModes[] = {osg::TexGen::OBJECT_LINEAR, osg::TexGen::EYE_LINEAR,
                                                   osg::TexGen::SPHERE_MAP, osg::TexGen::NORMAL_MAP,
                                                   osg::TexGen::REFLECTION_MAP};
        tg->setMode(kModes[b.u8() % 5]);
        tg->setPlane(osg::TexGen::S, osg::Plane(b.f(), b.f(), b.f(), b.f()));
        tg->setPlane(osg::TexGen::T, osg::Plane(b.f(), b.f(), b.f(), b.f()));
        const unsigned u = unit(b);
        setTexAttr(ss, u, tg.get(), stateValue(b));
        ss.setTextureMode(u, GL_TEXTURE_GEN_S, stateValue(b));
        ss.setTextureMode(u, GL_TEXTURE_GEN_T, stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        osg::Matrixd m;
        for (int i = 0; i < 16; ++i) m.ptr()[i] = b.f();
        setTexAttr(ss, unit(b), new osg::TexMat(m), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::TexEnvCombine> c = new osg::TexEnvCombine;
        static const GLint kCombine[] = {GL_REPLACE,     GL_MODULATE, GL_ADD,      GL_ADD_SIGNED,
                                         GL_INTERPOLATE, GL_SUBTRACT, GL_DOT3_RGB, GL_DOT3_RGBA};
        static const GLint kSource[] = {GL_TEXTURE, GL_CONSTANT, GL_PRIMARY_COLOR, GL_PREVIOUS, GL_TEXTURE0};
        static const GLint kOperand[] = {GL_SRC_COLOR, GL_ONE_MINUS_SRC_COLOR, GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA};
        c->setCombine_RGB(kCombine[b.u8() % 8]);
        c->setCombine_Alpha(kCombine[b.u8() % 6]);
        c->setSource0_RGB(kSource[b.u8() % 5]);
        c->setSource1_RGB(kSource[b.u8() % 5]);
        c->setSource2_RGB(kSource[b.u8() % 5]);
        c->setOperand0_RGB(kOperand[b.u8() % 4]);
        c->setOperand1_RGB(kOperand[b.u8() % 4]);
        c->setScale_RGB(b.f());
        c->setScale_Alpha(b.f());
        c->setConstantColor(b.v4());
        setTexAttr(ss, unit(b), c.get(), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::TextureCubeMap> cm = new osg::TextureCubeMap;
        for (unsigned face = 0; face < 6; ++face)
            if (b.u8() < 230) cm->setImage(face, tinyImage(b).get());
        setTexAttrModes(ss, unit(b), cm.get(), stateValue(b));
    },
    [](Bytes& b, osg::StateSet& ss) { ss.setMode(GL_BLEND, stateValue(b)); },
    [](Bytes& b, osg::StateSet& ss) {
        ss.setRenderingHint(b.flag() ? osg::StateSet::TRANSPARENT_BIN : osg::StateSet::OPAQUE_BIN);
    },
    // BlendFuncSeparate: four factors of their own, the constant ones with a BlendColor.
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::BlendFunc> bf = new osg::BlendFunc;
        bf->setSourceRGB(blendFactor(b));
        bf->setDestinationRGB(blendFactor(b));
        bf->setSourceAlpha(blendFactor(b));
        bf->setDestinationAlpha(blendFactor(b));
        setAttrModes(ss, bf.get(), stateValue(b));
        if (b.flag()) setAttr(ss, new osg::BlendColor(b.v4()), stateValue(b));
        if (b.flag()) ss.setMode(GL_BLEND, stateValue(b));
    },
    // TexGen with all four planes (R and Q too) and each coordinate's mode.
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
        tg->setMode(kTexGenModes[b.u8() % 5]);
        for (auto c : {osg::TexGen::S, osg::TexGen::T, osg::TexGen::R, osg::TexGen::Q})
            tg->setPlane(c, osg::Plane(b.f(), b.f(), b.f(), b.f()));
        const unsigned u = unit(b);
        setTexAttr(ss, u, tg.get(), stateValue(b));
        for (GLenum m : {GL_TEXTURE_GEN_S, GL_TEXTURE_GEN_T, GL_TEXTURE_GEN_R, GL_TEXTURE_GEN_Q})
            if (b.u8() > 60) ss.setTextureMode(u, m, stateValue(b));
    },
    // TexEnvCombine with every source and operand, alpha ones included,
    // sources naming any texture unit.
    [](Bytes& b, osg::StateSet& ss) {
        osg::ref_ptr<osg::TexEnvCombine> c = new osg::TexEnvCombine;
        c->setCombine_RGB(combineFunc(b));
        c->setCombine_Alpha(combineFunc(b));
        c->setSource0_RGB(combineSource(b));
        c->setSource1_RGB(combineSource(b));
        c->setSource2_RGB(combineSource(b));
        c->setSource0_Alpha(combineSource(b));
        c->setSource1_Alpha(combineSource(b));
        c->setSource2_Alpha(combineSource(b));
        c->setOperand0_RGB(kOperands[b.u8() % 4]);
        c->setOperand1_RGB(kOperands[b.u8() % 4]);
        c->setOperand2_RGB(kOperands[b.u8() % 4]);
        c->setOperand0_Alpha(kOperands[2 + b.u8() % 2]);
        c->setOperand1_Alpha(kOperands[2 + b.u8() % 2]);
        c->setOperand2_Alpha(kOperands[2 + b.u8() % 2]);
        c->setScale_RGB(b.f());
        c->setScale_Alpha(b.f());
        c->setConstantColor(b.v4());
        setTexAttr(ss, unit(b), c.get(), stateValue(b));
    },
};

osg::ref_ptr<osg::StateSet> stateSet(Bytes& b) {
    osg::ref_ptr<osg::StateSet> ss = new osg::StateSet;
    const int n = 1 + b.u8() % 4;
    for (int i = 0; i < n; ++i) {
        const size_t k = b.u8() % (sizeof kAttributes / sizeof kAttributes[0]);
        kAttributes[k](b, *ss);
        if (b.made) ++b.made->attributesMade[k];
    }
    return ss;
}

/// An array of `n` elements of one of several types.
osg::ref_ptr<osg::Array> array(Bytes& b, unsigned n, int kind) {
    switch (kind % 6) {
        case 0: {
            osg::ref_ptr<osg::Vec3Array> a = new osg::Vec3Array;
            for (unsigned i = 0; i < n; ++i) a->push_back(b.v3());
            return a;
        }
        case 1: {
            osg::ref_ptr<osg::Vec4Array> a = new osg::Vec4Array;
            for (unsigned i = 0; i < n; ++i) a->push_back(b.v4());
            return a;
        }
        case 2: {
            osg::ref_ptr<osg::Vec2Array> a = new osg::Vec2Array;
            for (unsigned i = 0; i < n; ++i) a->push_back(b.v2());
            return a;
        }
        case 3: {
            osg::ref_ptr<osg::Vec3dArray> a = new osg::Vec3dArray;
            for (unsigned i = 0; i < n; ++i) a->push_back(osg::Vec3d(b.v3()));
            return a;
        }
        case 4: {
            osg::ref_ptr<osg::Vec4ubArray> a = new osg::Vec4ubArray;
            for (unsigned i = 0; i < n; ++i) a->push_back(osg::Vec4ub(b.u8(), b.u8(), b.u8(), b.u8()));
            return a;
        }
        default: {
            osg::ref_ptr<osg::FloatArray> a = new osg::FloatArray;
            for (unsigned i = 0; i < n; ++i) a->push_back(b.f());
            return a;
        }
    }
}

osg::Array::Binding binding(Bytes& b) {
    static const osg::Array::Binding kBindings[] = {osg::Array::BIND_OFF, osg::Array::BIND_OVERALL,
                                                    osg::Array::BIND_PER_PRIMITIVE_SET, osg::Array::BIND_PER_VERTEX,
                                                    osg::Array::BIND_UNDEFINED};
    return kBindings[b.u8() % 5];
}

unsigned index(Bytes& b, unsigned nv) {
    const uint8_t k = b.u8();
    if (k < 230) return nv ? k % nv : k;
    return k < 250 ? nv + k % 4 : b.u32();  // out of range, sometimes far
}

osg::ref_ptr<osg::Geometry> geometry(Bytes& b) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    const uint8_t nk = b.u8();
    const unsigned nv = nk < 16 ? nk % 3 : 3 + nk % 10;  // sometimes none or too few
    // Mostly Vec3 vertices; sometimes another type (some unsupported).
    const uint8_t vk = b.u8();
    b.tame(true);
    g->setVertexArray(array(b, nv, vk < 200 ? 0 : vk).get());
    b.tame(false);
    auto attach = [&](auto set) {
        const uint8_t k = b.u8();
        if (k < 60) return;
        unsigned n = k < 160 ? nv : b.u8() % 14;  // matching or any length
        osg::ref_ptr<osg::Array> a = array(b, n, b.u8() < 200 ? 0 : b.u8());
        a->setBinding(binding(b));
        set(a.get());
    };
    attach([&](osg::Array* a) { g->setNormalArray(a); });
    attach([&](osg::Array* a) {
        osg::ref_ptr<osg::Array> c = b.flag() ? array(b, a->getNumElements(), 1) : osg::ref_ptr<osg::Array>(a);
        c->setBinding(a->getBinding());
        g->setColorArray(c.get());
    });
    attach([&](osg::Array* a) { g->setTexCoordArray(unit(b), a); });
    const int sets = 1 + b.u8() % 3;
    for (int s = 0; s < sets; ++s) {
        // The modes 0 (POINTS) to 9 (POLYGON), the adjacency modes and patches.
        const GLenum mode = b.u8() % 15;
        const uint8_t kind = b.u8() % 5;
        if (kind == 0) {
            const uint8_t k = b.u8();
            const GLint first = k < 240 ? GLint(k % 3) : GLint(b.u32());
            const uint8_t c = b.u8();
            const GLsizei count = c < 240 ? GLsizei(nv ? c % (nv + 1) : c % 4) : GLsizei(b.u32() & 0x7fffffff);
            g->addPrimitiveSet(new osg::DrawArrays(mode, first, count));
        } else if (kind == 1) {
            osg::ref_ptr<osg::DrawArrayLengths> l = new osg::DrawArrayLengths(mode, b.u8() % 4);
            for (int i = 0, n = b.u8() % 4; i < n; ++i) l->push_back(b.u8() % 8);
            g->addPrimitiveSet(l.get());
        } else {
            const int n = b.u8() % 16;
            osg::ref_ptr<osg::DrawElements> e;
            if (kind == 2)
                e = new osg::DrawElementsUByte(mode);
            else if (kind == 3)
                e = new osg::DrawElementsUShort(mode);
            else
                e = new osg::DrawElementsUInt(mode);
            for (int i = 0; i < n; ++i) e->addElement(index(b, nv));
            g->addPrimitiveSet(e.get());
        }
    }
    if (b.u8() > 200) g->setStateSet(stateSet(b).get());
    return g;
}

osg::ref_ptr<osg::Light> light(Bytes& b) {
    osg::ref_ptr<osg::Light> l = new osg::Light(b.u8() % 10);
    l->setPosition(b.v4());
    if (b.flag()) l->setPosition(osg::Vec4(b.v3(), b.flag() ? 0.f : 1.f));
    l->setDirection(b.v3());
    l->setAmbient(b.v4());
    l->setDiffuse(b.v4());
    l->setSpecular(b.v4());
    l->setSpotCutoff(b.flag() ? 180.f : b.f());
    l->setSpotExponent(b.f());
    l->setConstantAttenuation(b.f());
    l->setLinearAttenuation(b.f());
    l->setQuadraticAttenuation(b.f());
    return l;
}

osg::Matrixd matrix(Bytes& b) {
    switch (b.u8() % 5) {
        case 0:
            return osg::Matrixd::translate(b.v3());
        case 1:
            return osg::Matrixd::scale(b.v3());  // zero: singular
        case 2:
            return osg::Matrixd::rotate(b.f(), b.v3());
        case 3: {
            osg::Matrixd m;
            for (int i = 0; i < 16; ++i) m.ptr()[i] = b.f();
            return m;
        }
        default:
            return osg::Matrixd();
    }
}

/// An AnimationPathCallback on a MatrixTransform or a
/// PositionAttitudeTransform: control points at any times (none, one,
/// equal or NaN ones), any loop mode, offset, multiplier and pivot.
osg::ref_ptr<osg::Group> animatedTransform(Bytes& b) {
    static const osg::AnimationPath::LoopMode kLoops[] = {osg::AnimationPath::SWING, osg::AnimationPath::LOOP,
                                                          osg::AnimationPath::NO_LOOPING};
    osg::ref_ptr<osg::AnimationPath> path = new osg::AnimationPath;
    path->setLoopMode(kLoops[b.u8() % 3]);
    for (int i = 0, n = b.u8() % 5; i < n; ++i)
        path->insert(b.f(), osg::AnimationPath::ControlPoint(b.v3(), osg::Quat(b.f(), b.f(), b.f(), b.f()), b.v3()));
    osg::ref_ptr<osg::AnimationPathCallback> cb = new osg::AnimationPathCallback(path.get(), b.f(), b.f());
    if (b.flag()) cb->setPivotPoint(b.v3());
    if (b.flag()) cb->setUseInverseMatrix(true);
    if (b.u8() > 230) cb->setPause(true);
    osg::ref_ptr<osg::Group> t;
    if (b.flag())
        t = new osg::MatrixTransform(matrix(b));
    else
        t = new osg::PositionAttitudeTransform;
    t->setUpdateCallback(cb.get());
    return t;
}

/// A Sequence: interval (ends counted from either side, past the
/// children too), duration, repeats and mode; its children's times are set
/// as they come (case 11 of buildScene).
osg::ref_ptr<osg::Sequence> sequence(Bytes& b) {
    osg::ref_ptr<osg::Sequence> seq = new osg::Sequence;
    static const osg::Sequence::LoopMode kLoops[] = {osg::Sequence::LOOP, osg::Sequence::SWING};
    static const osg::Sequence::SequenceMode kModes[] = {osg::Sequence::START, osg::Sequence::STOP,
                                                         osg::Sequence::PAUSE, osg::Sequence::RESUME};
    seq->setInterval(kLoops[b.u8() % 2], int(b.u8() % 5) - 2, int(b.u8() % 5) - 2);
    seq->setDuration(b.f(), int(b.u8() % 5) - 1);
    if (b.flag()) seq->setDefaultTime(b.f());
    seq->setClearOnStop(b.flag());
    seq->setMode(kModes[b.u8() % 4]);
    return seq;
}

/// A Switch an update callback toggles: at simulation time t it shows
/// child floor(t / period) modulo the children, as a file's own callback
/// (a toggling light, a blinking sign) would.
class ToggleByTime : public osg::NodeCallback {
public:
    explicit ToggleByTime(double period) : m_period(period) {}
    void operator()(osg::Node* node, osg::NodeVisitor* nv) override {
        auto* sw = node->asSwitch();
        const osg::FrameStamp* fs = nv ? nv->getFrameStamp() : nullptr;
        if (sw && fs && sw->getNumChildren()) {
            const double k = std::floor(fs->getSimulationTime() / m_period);
            const unsigned n = sw->getNumChildren();
            sw->setSingleChildOn(std::isfinite(k) && k >= 0 && k < 1e9 ? unsigned(k) % n : 0);
        }
        traverse(node, nv);
    }

private:
    double m_period;
};

/// An osgText label with the default font: any characters (control ones
/// and line breaks too), size, position, rotation, alignment, axis, size
/// mode, layout, colours, limits and decorations.
osg::ref_ptr<osgText::Text> label(Bytes& b) {
    osg::ref_ptr<osgText::Text> t = new osgText::Text;
    std::string text;
    for (int i = 0, n = b.u8() % 7; i < n; ++i) {
        const uint8_t c = b.u8();
        text.push_back(c < 200 ? char(' ' + c % 95) : c < 210 ? '\n' : char(c));
    }
    t->setCharacterSize(b.f(), b.flag() ? 1.f : b.f());
    t->setPosition(b.v3());
    if (b.flag()) t->setRotation(osg::Quat(b.f(), b.f(), b.f(), b.f()));
    t->setAlignment(osgText::TextBase::AlignmentType(b.u8() % 15));
    t->setAxisAlignment(osgText::TextBase::AxisAlignment(b.u8() % 8));
    t->setCharacterSizeMode(osgText::TextBase::CharacterSizeMode(b.u8() % 3));
    if (b.flag()) t->setAutoRotateToScreen(true);
    t->setLayout(osgText::TextBase::Layout(b.u8() % 3));
    t->setColor(b.v4());
    if (b.u8() > 200) t->setMaximumWidth(b.f());
    if (b.u8() > 200) t->setMaximumHeight(b.f());
    if (b.u8() > 200) t->setLineSpacing(b.f());
    if (b.u8() > 220) t->setDrawMode(b.u8() % 16);
    if (b.u8() > 220) t->setBackdropType(osgText::Text::BackdropType(b.u8() % 10));
    if (b.u8() > 200) {
        t->setColorGradientMode(osgText::Text::ColorGradientMode(b.u8() % 3));
        t->setColorGradientCorners(b.v4(), b.v4(), b.v4(), b.v4());
    }
    t->setText(text);
    return t;
}

/// The simulation time the graph is posed at: mostly a few seconds, often
/// zero or a special value (negative, NaN, huge).
double simulationTime(Bytes& b) {
    const uint8_t k = b.u8();
    if (k < 40) return 0;
    if (k < 200) return double(b.u8()) / 16.0 + double(b.u8()) / 4096.0;  // 0 .. 16 s, off the 60 Hz grid
    return b.f();
}

}  // namespace

size_t attributeKinds() {
    return sizeof kAttributes / sizeof kAttributes[0];
}

size_t nodeKinds() {
    return kNodeKinds;
}

FuzzScene buildScene(const uint8_t* data, size_t size) {
    Bytes b(data, size);
    FuzzScene out;
    out.attributesMade.assign(attributeKinds(), 0);
    out.nodesMade.assign(kNodeKinds, 0);
    b.made = &out;
    RenderSettings& s = out.settings;
    s.width = 8;
    s.height = 8;
    s.depth = 3;
    s.threads = 1;
    s.tileSize = 4;
    const uint8_t head = b.u8();
    s.accel = head < 232 ? AccelKind::Embree : head < 244 ? AccelKind::KdTree : AccelKind::None;
    s.headlight = !(head & 1) || head < 128;
    // From a bit of the same byte: the findings' bytes keep their meaning.
    s.texgen = head & 2 ? TexgenAt::Vertex : TexgenAt::Hit;
    if (b.u8() > 220) s.spp = 2;
    if (b.u8() > 200) s.mip = MipMode(b.u8() % 4);
    s.time = simulationTime(b);

    osg::ref_ptr<osg::Group> root = new osg::Group;
    std::vector<osg::Group*> open{root.get()};
    std::vector<osg::ref_ptr<osg::Node>> made;  // for shared children
    int nodes = 0;
    while (!b.done() && nodes < 48) {
        osg::Group* parent = open.back();
        osg::ref_ptr<osg::Node> n;
        osg::Group* group = nullptr;
        const uint8_t op = b.u8();
        const unsigned kind = op < 64 ? 2 : op % kNodeKinds;  // geodes most often
        ++out.nodesMade[kind];
        switch (kind) {
            case 0:
                group = new osg::Group;
                break;
            case 1:
                group = new osg::MatrixTransform(matrix(b));
                break;
            case 2:
            case 3: {
                osg::ref_ptr<osg::Geode> geode = new osg::Geode;
                for (int i = 0, k = 1 + b.u8() % 2; i < k; ++i) geode->addDrawable(geometry(b).get());
                n = geode;
                break;
            }
            case 4: {
                osg::ref_ptr<osg::Billboard> bb = new osg::Billboard;
                bb->setMode(osg::Billboard::Mode(b.u8() % 3));
                bb->setAxis(b.v3());
                bb->setNormal(b.v3());
                bb->addDrawable(geometry(b).get(), b.v3());
                n = bb;
                break;
            }
            case 5:
                group = new osg::LOD;  // its children's ranges: case 11
                break;
            case 6: {
                auto* sw = new osg::Switch;
                sw->setNewChildDefaultValue(b.flag());
                group = sw;
                break;
            }
            case 7: {
                auto* ls = new osg::LightSource;
                ls->setLight(light(b).get());
                ls->setReferenceFrame(b.flag() ? osg::LightSource::RELATIVE_RF : osg::LightSource::ABSOLUTE_RF);
                ls->setLocalStateSetModes(stateValue(b));
                group = ls;
                break;
            }
            case 8:
                if (open.size() > 1) open.pop_back();
                continue;
            case 9:
                parent->getOrCreateStateSet()->merge(*stateSet(b));
                continue;
            case 10:
                if (!made.empty()) parent->addChild(made[b.u8() % made.size()].get());
                continue;
            case 11:
                if (auto* lod = dynamic_cast<osg::LOD*>(parent))
                    lod->setRange(lod->getNumChildren() ? lod->getNumChildren() - 1 : 0, b.f(), b.f());
                else if (auto* sw = dynamic_cast<osg::Switch*>(parent)) {
                    if (sw->getNumChildren()) sw->setValue(b.u8() % sw->getNumChildren(), b.flag());
                } else if (auto* seq = dynamic_cast<osg::Sequence*>(parent))
                    seq->setTime(seq->getNumChildren() ? seq->getNumChildren() - 1 : 0, b.f());
                continue;
            case 12:
                group = animatedTransform(b).release();
                break;
            case 13:
                group = sequence(b).release();
                break;
            case 14: {
                auto* sw = new osg::Switch;
                sw->setUpdateCallback(new ToggleByTime(b.flag() ? 0.25 : double(b.f())));
                group = sw;
                break;
            }
            default: {
                osg::ref_ptr<osg::Geode> geode = new osg::Geode;
                geode->addDrawable(label(b).get());
                n = geode;
                break;
            }
        }
        if (group) {
            n = group;
            parent->addChild(group);
            open.push_back(group);
        } else {
            parent->addChild(n.get());
            made.push_back(n);  // leaves only: sharing them can make no cycle
        }
        if (b.u8() > 220) n->setStateSet(stateSet(b).get());
        ++nodes;
    }
    out.root = root;
    return out;
}

bool runScene(const uint8_t* data, size_t size) {
    static ThreadPool pool(1);
    FuzzScene fs = buildScene(data, size);
    try {
        PreparedScene ps = prepareSceneGraph(fs.root.get(), "fuzz-scene", fs.settings);
        RenderOutcome r = renderPrepared(ps, fs.settings, pool);
        volatile float sink = r.image.pixels.empty() ? 0.f : r.image.pixels[0].x;
        (void)sink;
        return true;
    } catch (const Error&) {
        return false;  // a clear refusal is the right outcome for a bad scene
    }
}

}  // namespace specula::fuzz

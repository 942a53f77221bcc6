#include "core/scene/extract_units.h"

#include <osg/Geometry>
#include <osg/TexEnv>
#include <osg/TexEnvCombine>
#include <osg/TexGen>
#include <osg/TexMat>
#include <osg/Texture2D>
#include <osg/TextureCubeMap>

#include "core/base/error.h"
#include "core/texture/texture_convert.h"

#ifndef GL_TEXTURE_CUBE_MAP
#define GL_TEXTURE_CUBE_MAP 0x8513
#endif

namespace specula {

namespace {

using Slot = TexUnitsFrame::Slot;

/// The unit's texture as GL samples it: a cube map when GL_TEXTURE_CUBE_MAP
/// is on (it takes precedence over 2D), else a 2D texture; null when none.
const osg::Texture* activeTexture(const TexUnitsFrame::Unit& u, bool& cube) {
    cube = false;
    if (!u.texture.attr) return nullptr;
    if (u.cube.on) {
        if (auto* c = dynamic_cast<const osg::TextureCubeMap*>(u.texture.attr)) {
            for (unsigned f = 0; f < 6; ++f)
                if (!c->getImage(f)) return nullptr;  // incomplete: GL disables the unit
            cube = true;
            return c;
        }
    }
    if (u.tex2D.on)
        if (auto* t = dynamic_cast<const osg::Texture2D*>(u.texture.attr))
            if (t->getImage()) return t;
    return nullptr;
}

TexCoordSource sourceOf(int mode) {
    switch (mode) {
        case osg::TexGen::EYE_LINEAR:
            return TexCoordSource::EyeLinear;
        case osg::TexGen::SPHERE_MAP:
            return TexCoordSource::SphereMap;
        case osg::TexGen::NORMAL_MAP:
            return TexCoordSource::NormalMap;
        case osg::TexGen::REFLECTION_MAP:
            return TexCoordSource::ReflectionMap;
        default:
            return TexCoordSource::ObjectLinear;
    }
}

CombineFunc funcOf(int f) {
    switch (f) {
        case osg::TexEnvCombine::REPLACE:
            return CombineFunc::Replace;
        case osg::TexEnvCombine::ADD:
            return CombineFunc::Add;
        case osg::TexEnvCombine::ADD_SIGNED:
            return CombineFunc::AddSigned;
        case osg::TexEnvCombine::INTERPOLATE:
            return CombineFunc::Interpolate;
        case osg::TexEnvCombine::SUBTRACT:
            return CombineFunc::Subtract;
        case osg::TexEnvCombine::DOT3_RGB:
            return CombineFunc::Dot3Rgb;
        case osg::TexEnvCombine::DOT3_RGBA:
            return CombineFunc::Dot3Rgba;
        default:
            return CombineFunc::Modulate;
    }
}

CombineArg argOf(int source, int operand) {
    CombineArg a;
    switch (source) {
        case osg::TexEnvCombine::CONSTANT:
            a.source = uint8_t(CombineSource::Constant);
            break;
        case osg::TexEnvCombine::PRIMARY_COLOR:
            a.source = uint8_t(CombineSource::Primary);
            break;
        case osg::TexEnvCombine::PREVIOUS:
            a.source = uint8_t(CombineSource::Previous);
            break;
        default:
            if (source >= osg::TexEnvCombine::TEXTURE0 && source <= osg::TexEnvCombine::TEXTURE7)
                a.source = uint8_t(uint8_t(CombineSource::Texture0) + (source - osg::TexEnvCombine::TEXTURE0));
            else
                a.source = uint8_t(CombineSource::Texture);
    }
    switch (operand) {
        case osg::TexEnvCombine::ONE_MINUS_SRC_COLOR:
            a.operand = CombineOperand::OneMinusSrcColor;
            break;
        case osg::TexEnvCombine::SRC_ALPHA:
            a.operand = CombineOperand::SrcAlpha;
            break;
        case osg::TexEnvCombine::ONE_MINUS_SRC_ALPHA:
            a.operand = CombineOperand::OneMinusSrcAlpha;
            break;
        default:
            a.operand = CombineOperand::SrcColor;
    }
    return a;
}

bool genOn(const TexUnitsFrame::Unit& u) {
    return u.texGen.attr && (u.genS.on || u.genT.on || u.genR.on || u.genQ.on);
}

}  // namespace

TexEnvMode toTexEnvMode(osg::TexEnv::Mode m) {
    switch (m) {
        case osg::TexEnv::DECAL:
            return TexEnvMode::Decal;
        case osg::TexEnv::BLEND:
            return TexEnvMode::Blend;
        case osg::TexEnv::REPLACE:
            return TexEnvMode::Replace;
        case osg::TexEnv::ADD:
            return TexEnvMode::Add;
        default:
            return TexEnvMode::Modulate;
    }
}

void applyTexUnits(TexUnitsFrame& f, const osg::StateSet* ss) {
    if (!ss) return;
    const auto& tal = ss->getTextureAttributeList();
    const auto& tml = ss->getTextureModeList();
    const size_t n = std::min<size_t>(std::max(tal.size(), tml.size()), kMaxTexUnits);
    for (size_t i = 0; i < n; ++i) {
        TexUnitsFrame::Unit& u = f.unit[i];
        const unsigned ui = unsigned(i);
        applyAttribute(u.texture, ss->getTextureAttributePair(ui, osg::StateAttribute::TEXTURE));
        applyAttribute(u.texEnv, ss->getTextureAttributePair(ui, osg::StateAttribute::TEXENV));
        applyAttribute(u.texGen, ss->getTextureAttributePair(ui, osg::StateAttribute::TEXGEN));
        applyAttribute(u.texMat, ss->getTextureAttributePair(ui, osg::StateAttribute::TEXMAT));
        if (i < tml.size())
            for (const auto& [mode, value] : tml[i]) {
                if (mode == GL_TEXTURE_2D) applyMode(u.tex2D, value);
                if (mode == GL_TEXTURE_CUBE_MAP) applyMode(u.cube, value);
                if (mode == GL_TEXTURE_GEN_S) applyMode(u.genS, value);
                if (mode == GL_TEXTURE_GEN_T) applyMode(u.genT, value);
                if (mode == GL_TEXTURE_GEN_R) applyMode(u.genR, value);
                if (mode == GL_TEXTURE_GEN_Q) applyMode(u.genQ, value);
            }
        if (i > 0 || u.texGen.attr || u.texMat.attr || u.cube.set ||
            dynamic_cast<const osg::TexEnvCombine*>(u.texEnv.attr))
            f.any = true;
    }
}

bool TexUnitExtractor::needsUnits(const TexUnitsFrame& f) const {
    if (!f.any) return false;
    bool cube = false;
    for (int i = 1; i < kMaxTexUnits; ++i)
        if (activeTexture(f.unit[i], cube)) return true;
    const TexUnitsFrame::Unit& u0 = f.unit[0];
    if (!activeTexture(u0, cube)) return false;
    return cube || genOn(u0) || u0.texMat.attr || dynamic_cast<const osg::TexEnvCombine*>(u0.texEnv.attr);
}

std::vector<const void*> TexUnitExtractor::key(const TexUnitsFrame& f) const {
    std::vector<const void*> k;
    for (const auto& u : f.unit) {
        bool cube = false;
        const osg::Texture* t = activeTexture(u, cube);
        if (!t) {
            k.push_back(nullptr);
            continue;
        }
        k.push_back(t);
        k.push_back(u.texEnv.attr);
        k.push_back(genOn(u) ? u.texGen.attr : nullptr);
        k.push_back(reinterpret_cast<const void*>(uintptr_t(u.genS.on) | uintptr_t(u.genT.on) << 1 |
                                                  uintptr_t(u.genR.on) << 2 | uintptr_t(u.genQ.on) << 3 |
                                                  uintptr_t(cube) << 4));
        k.push_back(u.texMat.attr);
    }
    return k;
}

int TexUnitExtractor::textureFor(const osg::Texture* tex, bool cube, const std::string& at) {
    auto it = m_textureIds.find({tex, cube});
    if (it != m_textureIds.end()) return it->second;
    const int id = int(m_scene.textures.size());
    if (cube) {
        static const char* kFaces[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
        for (unsigned f = 0; f < 6; ++f)
            m_scene.textures.push_back(convertTextureImage(*tex, tex->getImage(f), at + ": cube map face " + kFaces[f],
                                                           m_maxTexels, m_scene.textures));
    } else {
        auto* t2 = static_cast<const osg::Texture2D*>(tex);
        m_scene.textures.push_back(convertTexture(*t2, at, m_maxTexels, m_scene.textures));
    }
    m_textureIds[{tex, cube}] = id;
    return id;
}

void TexUnitExtractor::build(const TexUnitsFrame& f, Material& m, const std::string& at) {
    m.firstUnit = uint32_t(m_scene.texUnits.size());
    m.texture = -1;
    int count = 0;
    for (int i = 0; i < kMaxTexUnits; ++i) {
        const TexUnitsFrame::Unit& u = f.unit[i];
        bool cube = false;
        const osg::Texture* t = activeTexture(u, cube);
        if (!t) continue;
        TexUnit tu;
        std::array<osg::Plane, 4> planes;
        tu.unit = uint8_t(i);
        tu.cube = cube;
        tu.texture = textureFor(t, cube, at);
        m_scene.features.cubeMaps |= cube;
        if (auto* tg = dynamic_cast<const osg::TexGen*>(u.texGen.attr); tg && genOn(u)) {
            const TexCoordSource src = sourceOf(tg->getMode());
            // What osg::TexGen::apply sets: all four for the linear modes,
            // s, t, r for NORMAL_MAP / REFLECTION_MAP, s, t for SPHERE_MAP.
            const int gens = src == TexCoordSource::SphereMap                                           ? 2
                             : src == TexCoordSource::NormalMap || src == TexCoordSource::ReflectionMap ? 3
                                                                                                        : 4;
            const bool on[4] = {u.genS.on, u.genT.on, u.genR.on, u.genQ.on};
            for (int c = 0; c < gens; ++c)
                if (on[c]) tu.source[c] = src;
            for (int c = 0; c < 4; ++c) planes[c] = tg->getPlane(osg::TexGen::Coord(c));
            m_scene.features.texGen = true;
        }
        if (auto* tm = dynamic_cast<const osg::TexMat*>(u.texMat.attr)) {
            const osg::Matrix& mm = tm->getMatrix();
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) tu.texMat[r * 4 + c] = float(mm(r, c));
            tu.hasTexMat = true;
        }
        if (auto* comb = dynamic_cast<const osg::TexEnvCombine*>(u.texEnv.attr)) {
            tu.combine = true;
            TexCombine& c = tu.comb;
            c.rgb = funcOf(comb->getCombine_RGB());
            c.alpha = funcOf(comb->getCombine_Alpha());
            c.rgbArg[0] = argOf(comb->getSource0_RGB(), comb->getOperand0_RGB());
            c.rgbArg[1] = argOf(comb->getSource1_RGB(), comb->getOperand1_RGB());
            c.rgbArg[2] = argOf(comb->getSource2_RGB(), comb->getOperand2_RGB());
            c.alphaArg[0] = argOf(comb->getSource0_Alpha(), comb->getOperand0_Alpha());
            c.alphaArg[1] = argOf(comb->getSource1_Alpha(), comb->getOperand1_Alpha());
            c.alphaArg[2] = argOf(comb->getSource2_Alpha(), comb->getOperand2_Alpha());
            c.rgbScale = comb->getScale_RGB();
            c.alphaScale = comb->getScale_Alpha();
            const osg::Vec4& k = comb->getConstantColor();
            tu.envColor = {k.r(), k.g(), k.b(), k.a()};
            m_scene.features.texCombine = true;
        } else if (auto* te = dynamic_cast<const osg::TexEnv*>(u.texEnv.attr)) {
            tu.env = toTexEnvMode(te->getMode());
            const osg::Vec4& k = te->getColor();
            tu.envColor = {k.r(), k.g(), k.b(), k.a()};
        }
        m_scene.texUnits.push_back(tu);
        m_planes.push_back(planes);
        ++count;
    }
    m.unitCount = uint8_t(count);
    if (count > 1) m_scene.features.multiTexture = true;
    if (count > 0 && m_scene.texCoords.size() < size_t(kMaxTexUnits)) m_scene.texCoords.resize(kMaxTexUnits);
}

void TexUnitExtractor::emitVertex(const Material& m, const osg::Geometry& g, unsigned idx, const osg::Vec3d& obj) {
    emitVertexAt(m, g, idx, obj, m_scene.positions.size() - 1);  // the vertex just appended
}

void TexUnitExtractor::emitVertexAt(const Material& m, const osg::Geometry& g, unsigned idx, const osg::Vec3d& obj,
                                    size_t vertex) {
    for (uint32_t k = 0; k < m.unitCount; ++k) {
        TexUnit& tu = m_scene.texUnits[m.firstUnit + k];
        Vec4 c{0, 0, 0, 1};
        if (const osg::Array* a = g.getTexCoordArray(tu.unit); a && idx < a->getNumElements()) {
            switch (a->getType()) {
                case osg::Array::Vec2ArrayType: {
                    const auto& v = (*static_cast<const osg::Vec2Array*>(a))[idx];
                    c = {v.x(), v.y(), 0, 1};
                    break;
                }
                case osg::Array::Vec3ArrayType: {
                    const auto& v = (*static_cast<const osg::Vec3Array*>(a))[idx];
                    c = {v.x(), v.y(), v.z(), 1};
                    break;
                }
                case osg::Array::Vec4ArrayType: {
                    const auto& v = (*static_cast<const osg::Vec4Array*>(a))[idx];
                    c = {v.x(), v.y(), v.z(), v.w()};
                    break;
                }
                case osg::Array::FloatArrayType:
                    c.x = (*static_cast<const osg::FloatArray*>(a))[idx];
                    break;
                default:
                    break;
            }
        }
        float* cc[4] = {&c.x, &c.y, &c.z, &c.w};
        for (int i = 0; i < 4; ++i)
            if (tu.source[i] == TexCoordSource::ObjectLinear || tu.source[i] == TexCoordSource::EyeLinear) {
                // EYE_LINEAR: GL multiplies the plane by the inverse of the
                // modelview in effect when the TexGen is applied, which OSG
                // loads for the drawable before applying its state, so the
                // plane acts on the drawable's own coordinates as
                // OBJECT_LINEAR's does (docs/rendering-model.md, section 6).
                *cc[i] = float(m_planes[m.firstUnit + k][size_t(i)].distance(obj));
            }
        if (tu.hasTexMat && !tu.viewDependent()) {
            // Linear in the vertex: applied here, interpolation stays exact.
            const float* M = tu.texMat;
            c = {c.x * M[0] + c.y * M[4] + c.z * M[8] + c.w * M[12], c.x * M[1] + c.y * M[5] + c.z * M[9] + c.w * M[13],
                 c.x * M[2] + c.y * M[6] + c.z * M[10] + c.w * M[14],
                 c.x * M[3] + c.y * M[7] + c.z * M[11] + c.w * M[15]};
        }
        auto& arr = m_scene.texCoords[tu.unit];
        arr.resize(vertex, Vec4{0, 0, 0, 1});
        arr.push_back(c);
    }
}

void TexUnitExtractor::finish() {
    // The TexMat of a unit that is not view-dependent is in its coordinates.
    for (TexUnit& tu : m_scene.texUnits)
        if (!tu.viewDependent()) tu.hasTexMat = false;
    for (auto& arr : m_scene.texCoords)
        if (!arr.empty()) arr.resize(m_scene.positions.size(), Vec4{0, 0, 0, 1});
}

}  // namespace specula

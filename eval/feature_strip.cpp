// feature_strip.cpp - see feature_strip.h.
#include "eval/feature_strip.h"

#include <algorithm>
#include <osg/Drawable>
#include <osg/NodeVisitor>
#include <osg/StateSet>
#include <set>
#include <vector>

namespace specula {

namespace {

const struct {
    const char* word;
    StrippedFeature feature;
} kFeatures[] = {
    {"texgen", StrippedFeature::TexGen},        {"units", StrippedFeature::ExtraUnits},
    {"textures", StrippedFeature::Textures},    {"blend", StrippedFeature::Blend},
    {"alpha-test", StrippedFeature::AlphaTest}, {"fog", StrippedFeature::Fog},
};

// Removes everything a texture unit holds: its attributes (texture, TexEnv,
// TexEnvCombine, TexGen, TexMat, ...) and its modes.
bool clearUnit(osg::StateSet& ss, unsigned unit) {
    std::vector<osg::StateAttribute*> attrs;
    if (unit < ss.getTextureAttributeList().size())
        for (const auto& a : ss.getTextureAttributeList()[unit]) attrs.push_back(a.second.first.get());
    std::vector<osg::StateAttribute::GLMode> modes;
    if (unit < ss.getTextureModeList().size())
        for (const auto& m : ss.getTextureModeList()[unit]) modes.push_back(m.first);
    // Through the state set's own calls, so it drops itself from each
    // attribute's parents.
    for (osg::StateAttribute* a : attrs) ss.removeTextureAttribute(unit, a);
    for (osg::StateAttribute::GLMode m : modes) ss.removeTextureMode(unit, m);
    return !attrs.empty() || !modes.empty();
}

bool removeAttribute(osg::StateSet& ss, osg::StateAttribute::Type type) {
    if (!ss.getAttribute(type)) return false;
    ss.removeAttribute(type);
    return true;
}

bool removeMode(osg::StateSet& ss, osg::StateAttribute::GLMode mode) {
    if (ss.getModeList().count(mode) == 0) return false;
    ss.removeMode(mode);
    return true;
}

bool strip(osg::StateSet& ss, StrippedFeature f) {
    const unsigned units = unsigned(std::max(ss.getTextureAttributeList().size(), ss.getTextureModeList().size()));
    bool changed = false;
    switch (f) {
        case StrippedFeature::TexGen:
            for (unsigned u = 0; u < units; ++u)
                if (ss.getTextureAttribute(u, osg::StateAttribute::TEXGEN)) changed |= clearUnit(ss, u);
            break;
        case StrippedFeature::ExtraUnits:
            for (unsigned u = 1; u < units; ++u) changed |= clearUnit(ss, u);
            break;
        case StrippedFeature::Textures:
            for (unsigned u = 0; u < units; ++u) changed |= clearUnit(ss, u);
            break;
        case StrippedFeature::Blend:
            changed |= removeAttribute(ss, osg::StateAttribute::BLENDFUNC);
            changed |= removeAttribute(ss, osg::StateAttribute::BLENDEQUATION);
            changed |= removeAttribute(ss, osg::StateAttribute::BLENDCOLOR);
            changed |= removeMode(ss, GL_BLEND);
            break;
        case StrippedFeature::AlphaTest:
            changed |= removeAttribute(ss, osg::StateAttribute::ALPHAFUNC);
            changed |= removeMode(ss, GL_ALPHA_TEST);
            break;
        case StrippedFeature::Fog:
            changed |= removeAttribute(ss, osg::StateAttribute::FOG);
            changed |= removeMode(ss, GL_FOG);
            break;
    }
    return changed;
}

class StripVisitor : public osg::NodeVisitor {
public:
    explicit StripVisitor(StrippedFeature f) : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN), m_feature(f) {}
    void apply(osg::Node& node) override {
        visit(node.getStateSet());
        traverse(node);
    }
    void apply(osg::Drawable& d) override { visit(d.getStateSet()); }
    size_t changed = 0;

private:
    void visit(osg::StateSet* ss) {
        // A state set shared by several nodes is changed (and counted) once.
        if (ss && m_seen.insert(ss).second && strip(*ss, m_feature)) ++changed;
    }
    StrippedFeature m_feature;
    std::set<const osg::StateSet*> m_seen;
};

}  // namespace

bool parseStrippedFeature(const std::string& word, StrippedFeature& out) {
    for (const auto& k : kFeatures)
        if (word == k.word) {
            out = k.feature;
            return true;
        }
    return false;
}

std::vector<std::string> strippedFeatureNames() {
    std::vector<std::string> names;
    for (const auto& k : kFeatures) names.push_back(k.word);
    return names;
}

size_t stripFeature(osg::Node& root, StrippedFeature feature) {
    StripVisitor v(feature);
    root.accept(v);
    return v.changed;
}

}  // namespace specula

// feature_strip.h - a scene without one of its fixed-function features, so
// the feature's cost can be measured side by side on its own scene
// (scripts/feature_costs.sh, docs/performance.md "What each GL feature
// costs on its own scene").
#pragma once

#include <osg/Node>
#include <string>
#include <vector>

namespace specula {

enum class StrippedFeature {
    TexGen,      ///< every texture unit whose coordinates a TexGen makes (its texture, env, matrix, modes)
    ExtraUnits,  ///< texture units 1 and up: multi-texturing
    Textures,    ///< every texture unit
    Blend,       ///< GL_BLEND and BlendFunc / BlendEquation / BlendColor
    AlphaTest,   ///< GL_ALPHA_TEST and AlphaFunc
    Fog,         ///< GL_FOG and Fog
};

/// "texgen", "units", "textures", "blend", "alpha-test", "fog"; false for any other word.
bool parseStrippedFeature(const std::string& word, StrippedFeature& out);
std::vector<std::string> strippedFeatureNames();

/// Removes the feature from every state set of the graph (nodes' and
/// drawables'), in place. A unit counts as generated when its TexGen sits in
/// the same state set as its texture (as in the scenes this is for).
/// Returns the number of state sets changed.
size_t stripFeature(osg::Node& root, StrippedFeature feature);

}  // namespace specula

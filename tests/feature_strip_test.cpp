// The feature stripper behind the per-feature cost benches
// (eval/feature_strip.h): each variant loses exactly its feature, as the
// tracer sees it, and keeps the rest.
#include "eval/feature_strip.h"

#include <gtest/gtest.h>

#include <osg/StateSet>
#include <osgDB/ReadFile>

#include "core/render/renderer.h"

using namespace specula;

namespace {

osg::ref_ptr<osg::Node> bundled(const char* name) {
    osg::ref_ptr<osg::Node> n = osgDB::readRefNodeFile(std::string(SPECULA_SOURCE_DIR) + "/scenes/" + name);
    EXPECT_TRUE(n.valid()) << name;
    return n;
}

SceneFeatures featuresOf(osg::Node* root) {
    RenderSettings s;
    s.width = 8;
    s.height = 8;
    return prepareSceneGraph(root, "strip", s).scene.features;
}

}  // namespace

TEST(FeatureStrip, TexGenUnitsGoAndTheOtherUnitsStay) {
    osg::ref_ptr<osg::Node> root = bundled("texture-units.osgt");
    ASSERT_TRUE(root.valid());
    const SceneFeatures before = featuresOf(root.get());
    ASSERT_TRUE(before.texGen && before.cubeMaps && before.multiTexture && before.texCombine);
    EXPECT_GT(stripFeature(*root, StrippedFeature::TexGen), 0u);
    const SceneFeatures after = featuresOf(root.get());
    EXPECT_FALSE(after.texGen);
    EXPECT_FALSE(after.cubeMaps);  // the cube map's coordinates were generated
    EXPECT_TRUE(after.textures);
    EXPECT_TRUE(after.multiTexture);  // the light map and the bump-lit panel
    EXPECT_TRUE(after.texCombine);
    EXPECT_EQ(stripFeature(*root, StrippedFeature::TexGen), 0u);  // nothing left to remove
}

TEST(FeatureStrip, ExtraUnitsLeaveUnitZero) {
    osg::ref_ptr<osg::Node> root = bundled("texture-units.osgt");
    ASSERT_TRUE(root.valid());
    EXPECT_GT(stripFeature(*root, StrippedFeature::ExtraUnits), 0u);
    const SceneFeatures f = featuresOf(root.get());
    EXPECT_FALSE(f.multiTexture);
    EXPECT_TRUE(f.textures);
    EXPECT_TRUE(f.texGen);  // the sphere- and cube-mapped units are unit 0
    stripFeature(*root, StrippedFeature::Textures);
    EXPECT_FALSE(featuresOf(root.get()).textures);
}

TEST(FeatureStrip, FragmentStateFeaturesGoOneByOne) {
    osg::ref_ptr<osg::Node> root = bundled("fragment-state.osgt");
    ASSERT_TRUE(root.valid());
    SceneFeatures f = featuresOf(root.get());
    ASSERT_TRUE(f.blending && f.alphaTest && f.fog);
    EXPECT_GT(stripFeature(*root, StrippedFeature::Blend), 0u);
    f = featuresOf(root.get());
    EXPECT_FALSE(f.blending);
    EXPECT_TRUE(f.alphaTest && f.fog && f.faceCulling && f.flatShading);
    EXPECT_GT(stripFeature(*root, StrippedFeature::AlphaTest), 0u);
    f = featuresOf(root.get());
    EXPECT_FALSE(f.alphaTest);
    EXPECT_TRUE(f.fog);
    EXPECT_GT(stripFeature(*root, StrippedFeature::Fog), 0u);
    f = featuresOf(root.get());
    EXPECT_FALSE(f.fog);
    EXPECT_TRUE(f.faceCulling && f.flatShading && f.textures);
}

TEST(FeatureStrip, FeatureWordsParse) {
    StrippedFeature f;
    for (const std::string& w : strippedFeatureNames()) EXPECT_TRUE(parseStrippedFeature(w, f)) << w;
    EXPECT_FALSE(parseStrippedFeature("glsl", f));
}

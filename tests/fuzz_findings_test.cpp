// Regressions of what the libFuzzer target (tests/fuzz/fuzz_load.cpp) found,
// each cut down by hand to the construct that triggered it. All go through
// the fuzzer's own path: readSceneFromMemory (in-process), extraction, a
// tiny render; each must end in a specula::Error that names the problem.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <osg/Geode>
#include <osg/Group>
#include <string>

#include "core/base/error.h"
#include "core/render/renderer.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// A one-triangle .osgt scene; `stateSet` goes into the geometry and
/// `primitives` replaces its primitive set list.
std::string sceneText(const std::string& stateSet, const std::string& primitives) {
    return "#Ascii Scene\n#Version 161\n#Generator OpenSceneGraph 3.6.5\n\n"
           "osg::Geode {\n  UniqueID 1\n  Drawables 1 {\n    osg::Geometry {\n      UniqueID 2\n" +
           stateSet + primitives +
           "      VertexArray TRUE {\n        osg::Vec3Array {\n          UniqueID 5\n"
           "          Binding BIND_PER_VERTEX\n          vector 3 {\n            0 0 0\n            1 0 0\n"
           "            0 1 0\n          }\n        }\n      }\n    }\n  }\n}\n";
}

const std::string kTriangles =
    "      PrimitiveSetList 1 {\n        osg::DrawArrays {\n          UniqueID 6\n          Mode TRIANGLES\n"
    "          Count 3\n        }\n      }\n";

/// The fuzz target's settings: a tiny render on one thread.
RenderSettings tinySettings() {
    RenderSettings s;
    s.width = 8;
    s.height = 6;
    s.threads = 1;
    return s;
}

/// The error a fuzz input ends in; fails the test when it loads and renders.
std::string errorOf(const std::string& text) {
    const RenderSettings s = tinySettings();
    try {
        osg::ref_ptr<osg::Node> root = readSceneFromMemory(text, "osgt", "fuzz-input");
        PreparedScene ps = prepareSceneGraph(root.get(), "fuzz-input", s);
        ThreadPool pool(1);
        renderPrepared(ps, s, pool);
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "the input loaded and rendered";
    return {};
}

}  // namespace

// The cut-down scene itself is fine: the findings below are the one change each.
TEST(FuzzFindings, TheCutDownSceneRenders) {
    const RenderSettings s = tinySettings();
    osg::ref_ptr<osg::Node> root = readSceneFromMemory(sceneText("", kTriangles), "osgt", "fuzz-input");
    PreparedScene ps = prepareSceneGraph(root.get(), "fuzz-input", s);
    EXPECT_EQ(ps.scene.triangleCount(), 1u);
}

// crash-0c5c5c53: the reader resolves "UniqueID 2" inside a Texture2D's Image
// field to the Geometry with that id and casts it to osg::Image unchecked;
// extraction read the "image's" file name out of a Geometry (SIGSEGV).
TEST(FuzzFindings, ATextureImageThatIsAnotherObjectIsRefused) {
    const std::string stateSet =
        "      StateSet TRUE {\n        osg::StateSet {\n          UniqueID 3\n"
        "          TextureModeList 1 {\n            Data 1 {\n              GL_TEXTURE_2D ON\n            }\n          "
        "}\n"
        "          TextureAttributeList 1 {\n            Data 1 {\n              osg::Texture2D {\n"
        "                UniqueID 4\n                Image TRUE {\n                  ClassName osg::Image\n"
        "                  UniqueID 2\n                }\n              }\n              Value OFF\n"
        "            }\n          }\n        }\n      }\n";
    std::string e = errorOf(sceneText(stateSet, kTriangles));
    EXPECT_NE(e.find("refers to a Geometry, not an image"), std::string::npos) << e;
}

// timeout-dd53ec6b: a DrawArrays whose Count a mutation made ~2^31 kept the
// index check looping over every index for minutes; the range is now checked
// from its ends.
TEST(FuzzFindings, AHugeDrawArraysCountIsRefusedAtOnce) {
    const std::string huge =
        "      PrimitiveSetList 1 {\n        osg::DrawArrays {\n          UniqueID 6\n          Mode TRIANGLES\n"
        "          Count 2147483000\n        }\n      }\n";
    std::string e = errorOf(sceneText("", huge));
    EXPECT_NE(e.find("uses vertex index 2147482999 (it draws 0 to 2147482999) but the vertex array has 3 vertices"),
              std::string::npos)
        << e;
    const std::string negativeFirst =
        "      PrimitiveSetList 1 {\n        osg::DrawArrays {\n          UniqueID 6\n          Mode TRIANGLES\n"
        "          First -5\n          Count 3\n        }\n      }\n";
    e = errorOf(sceneText("", negativeFirst));
    EXPECT_NE(e.find("but the vertex array has 3 vertices"), std::string::npos) << e;
}

// crash-135f71d8 (kept whole as tests/fuzz/seeds/regress-reader-out-of-range.osgt,
// also a seed of the fuzzer): OSG's stream reader indexes an empty vector
// with at(); the std::out_of_range escaped the in-memory reader (the guarded
// loader already turned it into an error in its child).
TEST(FuzzFindings, AnExceptionInsideOsgsReaderBecomesAnError) {
    std::ifstream in(test::sourcePath("tests/fuzz/seeds/regress-reader-out-of-range.osgt"), std::ios::binary);
    ASSERT_TRUE(in);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string e = errorOf(text);
    EXPECT_NE(e.find("failed with an uncaught exception"), std::string::npos) << e;
}

// crash-cf549a0e: a group whose child list names the group's own UniqueID
// is its own child; every traversal (ours and OSG's getBound) recursed until
// the stack overflowed. Also: nesting too deep for OSG's recursive visitors.
TEST(FuzzFindings, AGroupThatContainsItselfIsRefused) {
    const std::string text =
        "#Ascii Scene\n#Version 161\n#Generator OpenSceneGraph 3.6.5\n\n"
        "osg::Group {\n  UniqueID 1\n  Name \"Loop\"\n  Children 1 {\n    osg::Group {\n      UniqueID 1\n    }\n  "
        "}\n}\n";
    std::string e = errorOf(text);
    EXPECT_NE(e.find("contains itself"), std::string::npos) << e;
    EXPECT_NE(e.find("Loop"), std::string::npos) << e;

    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::Group* g = root.get();
    for (size_t i = 0; i < kMaxGraphDepth + 5; ++i) {
        osg::ref_ptr<osg::Group> c = new osg::Group;
        g->addChild(c);
        g = c.get();
    }
    try {
        checkGraphStructure(root.get(), "deep");
        ADD_FAILURE() << "a graph nested deeper than the limit passed";
    } catch (const Error& err) {
        EXPECT_NE(std::string(err.what()).find("nested more than"), std::string::npos) << err.what();
    }
    // Shared instancing (a DAG) is fine: the same geode under two groups.
    osg::ref_ptr<osg::Group> dag = new osg::Group;
    osg::ref_ptr<osg::Group> a = new osg::Group, b = new osg::Group;
    osg::ref_ptr<osg::Geode> shared = new osg::Geode;
    a->addChild(shared);
    b->addChild(shared);
    dag->addChild(a);
    dag->addChild(b);
    EXPECT_NO_THROW(checkGraphStructure(dag.get(), "dag"));
}

// Copies that keep the graph's sharing (core/scene/graph_copy.h): a copy of
// an instanced graph is instanced as the source is (the same unique and drawn
// triangles, the same instances), renders the same bytes, shares nothing an
// edit changes with the source, and keeps a state set, texture or callback
// that the source shares shared in the copy.
#include "core/scene/graph_copy.h"

#include <gtest/gtest.h>

#include <osg/LightSource>
#include <osg/MatrixTransform>
#include <osg/NodeVisitor>
#include <osg/Texture2D>
#include <set>

#include "core/render/renderer.h"
#include "core/scene/graph_counts.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

osg::ref_ptr<osg::Texture2D> checker() {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(4, 4, 1, GL_RGBA, GL_UNSIGNED_BYTE);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            unsigned char* p = img->data(x, y);
            const bool on = (x + y) % 2 == 0;
            p[0] = on ? 220 : 30;
            p[1] = on ? 180 : 90;
            p[2] = on ? 40 : 200;
            p[3] = 255;
        }
    return new osg::Texture2D(img.get());
}

struct Scene {
    osg::ref_ptr<osg::Group> root;
    osg::ref_ptr<osg::Geode> ball;             // under six transforms
    osg::ref_ptr<osg::Geometry> sphere;        // ball's, and the one of "twin" (another Geode)
    osg::ref_ptr<osg::StateSet> padState;      // on both pads
    osg::ref_ptr<osg::Texture2D> texture;      // in the ball's and in the pads' state sets
    osg::ref_ptr<osg::Material> material;      // the ball's
    osg::ref_ptr<osg::Callback> callback;      // on two transforms
    osg::ref_ptr<osg::Vec3Array> padVertices;  // both pads' geometries
};

/// Six transforms of one textured Geode, a seventh of another Geode holding
/// the same sphere, two pads sharing one state set (whose texture is the
/// ball's) and one vertex array, a light.
Scene makeScene() {
    Scene s;
    s.root = new osg::Group;
    s.root->setName("root");
    s.sphere = test::makeSphere({0, 0, 0}, 1.f, 16, 10);
    const auto* v = static_cast<const osg::Vec3Array*>(s.sphere->getVertexArray());
    auto* uv = new osg::Vec2Array;
    for (const osg::Vec3& p : *v) uv->push_back({0.5f + 0.5f * p.x(), 0.5f + 0.5f * p.z()});
    s.sphere->setTexCoordArray(0, uv, osg::Array::BIND_PER_VERTEX);
    s.ball = test::geodeOf(s.sphere.get(), "ball");
    s.texture = checker();
    s.material = test::makeMaterial({0.2f, 0.2f, 0.2f, 1}, {0.9f, 0.8f, 0.7f, 1}, {0.5f, 0.5f, 0.5f, 1}, 40);
    s.ball->getOrCreateStateSet()->setTextureAttributeAndModes(0, s.texture.get(), osg::StateAttribute::ON);
    s.ball->getStateSet()->setAttributeAndModes(s.material.get(), osg::StateAttribute::ON);
    s.callback = new osg::Callback;
    for (int i = 0; i < 7; ++i) {
        auto* t = new osg::MatrixTransform(osg::Matrixd::rotate(0.4 * i, osg::Vec3d(0, 0, 1)) *
                                           osg::Matrixd::translate(2.4 * (i % 4) - 3.6, 0, 2.4 * (i / 4) - 1.2));
        t->setName("copy" + std::to_string(i));
        t->addChild(i < 6 ? s.ball.get() : test::geodeOf(s.sphere.get(), "twin").get());
        if (i < 2) t->setUpdateCallback(s.callback.get());
        s.root->addChild(t);
    }
    s.padState = new osg::StateSet;
    s.padState->setTextureAttributeAndModes(0, s.texture.get(), osg::StateAttribute::ON);
    osg::ref_ptr<osg::Geometry> first;
    for (int k = 0; k < 2; ++k) {
        osg::ref_ptr<osg::Geometry> pad = test::makeQuad(-6, -6, 6, 6, -2.5f);
        if (!first) first = pad;
        pad->setVertexArray(first->getVertexArray());  // two geometries, one array
        osg::ref_ptr<osg::Geode> g = test::geodeOf(pad.get(), k ? "pad1" : "pad0");
        g->setStateSet(s.padState.get());
        auto* t = new osg::MatrixTransform(osg::Matrixd::translate(0, 4.0 * k, -0.5 * k));
        t->addChild(g.get());
        s.root->addChild(t);
    }
    s.padVertices = static_cast<osg::Vec3Array*>(first->getVertexArray());
    s.root->addChild(test::makeLight(0, {2, -6, 8, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0.1f, 0.1f, 0.1f, 1},
                                     s.root->getOrCreateStateSet())
                         .get());
    return s;
}

RenderSettings small() {
    RenderSettings s;
    s.camera.eye = Vec3d(0, -14, 2);
    s.camera.center = Vec3d(0, 0, 0);
    s.camera.up = Vec3(0, 0, 1);
    s.width = 64;
    s.height = 48;
    s.threads = 2;
    s.depth = 3;
    s.accel = AccelKind::Embree;
    return s;
}

/// Every object of the graph an edit may change: nodes, drawables, state
/// sets, state attributes (textures too), callbacks; with its vertex
/// arrays and images in `data`.
struct Collect : osg::NodeVisitor {
    Collect() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
    std::set<const osg::Referenced*> editable, data;
    void add(const osg::StateSet* ss) {
        if (!ss) return;
        editable.insert(ss);
        for (const auto& a : ss->getAttributeList()) editable.insert(a.second.first.get());
        for (const auto& unit : ss->getTextureAttributeList())
            for (const auto& a : unit) {
                editable.insert(a.second.first.get());
                if (const auto* t = dynamic_cast<const osg::Texture*>(a.second.first.get()))
                    for (unsigned i = 0; i < t->getNumImages(); ++i) data.insert(t->getImage(i));
            }
    }
    void apply(osg::Node& n) override {
        editable.insert(&n);
        add(n.getStateSet());
        if (n.getUpdateCallback()) editable.insert(n.getUpdateCallback());
        if (const auto* ls = dynamic_cast<const osg::LightSource*>(&n)) editable.insert(ls->getLight());
        if (const osg::Geometry* g = n.asGeometry()) data.insert(g->getVertexArray());
        traverse(n);
    }
};

size_t commonObjects(const std::set<const osg::Referenced*>& a, const std::set<const osg::Referenced*>& b) {
    size_t n = 0;
    for (const auto* p : a) n += b.count(p);
    return n;
}

void expectSameCounts(osg::Node* source, osg::Node* copy, const std::string& what) {
    const GraphCounts a = countGraph(source), b = countGraph(copy);
    EXPECT_EQ(a.trianglesUnique, b.trianglesUnique) << what;
    EXPECT_EQ(a.trianglesDrawn, b.trianglesDrawn) << what;
    EXPECT_EQ(a.instances, b.instances) << what;
    EXPECT_EQ(a.sharedSubgraphs, b.sharedSubgraphs) << what;
    EXPECT_EQ(a.drawablesUnique, b.drawablesUnique) << what;
}

}  // namespace

TEST(GraphCopy, AnInstancedGraphsCopyIsInstancedAlikeAndRendersTheSameBytes) {
    Scene s = makeScene();
    const RenderSettings rs = small();
    const PreparedScene original = prepareSceneGraph(s.root.get(), "source", rs);
    ASSERT_EQ(original.scene.instances.size(), 7u) << "the sphere's seven paths";
    const Image before = test::renderGraph(s.root.get(), rs);
    for (osg::CopyOp::CopyFlags flags : {kEditableCopyFlags, osg::CopyOp::CopyFlags(osg::CopyOp::DEEP_COPY_ALL)}) {
        const std::string what = flags == kEditableCopyFlags ? "editable copy" : "deep copy";
        osg::ref_ptr<osg::Node> copy = copySharedGraph(s.root.get(), flags);
        ASSERT_TRUE(copy.valid());
        expectSameCounts(s.root.get(), copy.get(), what);
        const PreparedScene p = prepareSceneGraph(copy.get(), "copy", rs);
        EXPECT_EQ(p.scene.instances.size(), original.scene.instances.size()) << what;
        EXPECT_EQ(p.scene.prototypes.size(), original.scene.prototypes.size()) << what;
        EXPECT_EQ(p.scene.protoTriangles.size(), original.scene.protoTriangles.size()) << what;
        EXPECT_EQ(p.scene.triangleCount(), original.scene.triangleCount()) << what;
        const Image img = test::renderGraph(copy.get(), rs);
        EXPECT_TRUE(toRGB8(img) == toRGB8(before)) << what << ": the copy renders other bytes";
    }
}

TEST(GraphCopy, TheCopySharesNothingEditableWithTheSourceAndKeepsItsOwnSharing) {
    Scene s = makeScene();
    const RenderSettings rs = small();
    const Image before = test::renderGraph(s.root.get(), rs);
    Collect src;
    s.root->accept(src);
    const SharingCopyOp op(kEditableCopyFlags);
    osg::ref_ptr<osg::Node> copy = osg::clone(s.root.get(), op);
    Collect dst;
    copy->accept(dst);
    EXPECT_EQ(commonObjects(src.editable, dst.editable), 0u) << "an edit of the copy would reach the source";
    EXPECT_EQ(dst.editable.size(), src.editable.size()) << "one copy per object";
    // What the flags do not deep-copy stays the source's (vertex arrays, images).
    EXPECT_EQ(dst.data, src.data);

    // Shared in the source: one object, reached as often, in the copy.
    auto* ball = dynamic_cast<osg::Geode*>(op.copyOf(s.ball.get()));
    ASSERT_NE(ball, nullptr);
    EXPECT_EQ(ball->getNumParents(), 6u);
    for (unsigned i = 0; i < ball->getNumParents(); ++i)
        EXPECT_EQ(dst.editable.count(ball->getParent(i)), 1u) << "parent " << i << " is not the copy's";
    EXPECT_EQ(s.ball->getNumParents(), 6u) << "the source's node got parents";
    auto* sphere = dynamic_cast<osg::Geometry*>(op.copyOf(s.sphere.get()));
    ASSERT_NE(sphere, nullptr);
    EXPECT_EQ(sphere->getNumParents(), 2u) << "the ball's and the twin's";
    EXPECT_EQ(ball->getDrawable(0), sphere);
    auto* padState = dynamic_cast<osg::StateSet*>(op.copyOf(s.padState.get()));
    ASSERT_NE(padState, nullptr);
    EXPECT_EQ(padState->getNumParents(), 2u) << "both pads";
    auto* texture = dynamic_cast<osg::Texture2D*>(op.copyOf(s.texture.get()));
    ASSERT_NE(texture, nullptr);
    EXPECT_EQ(ball->getStateSet()->getTextureAttribute(0, osg::StateAttribute::TEXTURE), texture);
    EXPECT_EQ(padState->getTextureAttribute(0, osg::StateAttribute::TEXTURE), texture);
    EXPECT_EQ(texture->getImage(), s.texture->getImage()) << "images are not deep-copied";
    osg::Group* root = copy->asGroup();
    ASSERT_NE(root, nullptr);
    EXPECT_EQ(root->getChild(0)->getUpdateCallback(), root->getChild(1)->getUpdateCallback());
    EXPECT_NE(root->getChild(0)->getUpdateCallback(), s.callback.get());

    // Editing the copy leaves the source as it was, image and all.
    auto* material = dynamic_cast<osg::Material*>(op.copyOf(s.material.get()));
    ASSERT_NE(material, nullptr);
    material->setDiffuse(osg::Material::FRONT_AND_BACK, {0.1f, 0.9f, 0.1f, 1});
    auto* t = dynamic_cast<osg::MatrixTransform*>(root->getChild(3));
    ASSERT_NE(t, nullptr);
    t->setMatrix(t->getMatrix() * osg::Matrixd::translate(0.5, 0, 0.5));
    padState->setMode(GL_LIGHTING, osg::StateAttribute::OFF);
    EXPECT_EQ(s.material->getDiffuse(osg::Material::FRONT), osg::Vec4(0.9f, 0.8f, 0.7f, 1));
    EXPECT_EQ(s.padState->getMode(GL_LIGHTING), osg::StateAttribute::INHERIT);
    EXPECT_TRUE(toRGB8(test::renderGraph(s.root.get(), rs)) == toRGB8(before)) << "editing the copy changed the source";
    EXPECT_FALSE(toRGB8(test::renderGraph(copy.get(), rs)) == toRGB8(before)) << "the edits changed nothing";
}

TEST(GraphCopy, ADeepCopyCopiesDataOncePerObject) {
    Scene s = makeScene();
    const SharingCopyOp op(osg::CopyOp::DEEP_COPY_ALL);
    osg::ref_ptr<osg::Node> copy = osg::clone(s.root.get(), op);
    Collect src, dst;
    s.root->accept(src);
    copy->accept(dst);
    EXPECT_EQ(commonObjects(src.data, dst.data), 0u) << "DEEP_COPY_ALL shares arrays or images";
    EXPECT_EQ(dst.data.size(), src.data.size());
    auto* vertices = dynamic_cast<osg::Vec3Array*>(op.copyOf(s.padVertices.get()));
    ASSERT_NE(vertices, nullptr);
    EXPECT_EQ(vertices->size(), s.padVertices->size());
    // Both pads' geometries hold the one copy.
    size_t holders = 0;
    struct Pads : osg::NodeVisitor {
        Pads() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
        std::vector<const osg::Array*> arrays;
        void apply(osg::Geometry& g) override { arrays.push_back(g.getVertexArray()); }
    } pads;
    copy->accept(pads);
    for (const osg::Array* a : pads.arrays) holders += a == vertices;
    EXPECT_EQ(holders, 2u);
}

TEST(GraphCopy, NullAndUnflaggedKindsStayShared) {
    EXPECT_FALSE(copySharedGraph(nullptr, kEditableCopyFlags).valid());
    Scene s = makeScene();
    // Nodes only: the root and every node are copied, state sets stay the source's.
    osg::ref_ptr<osg::Node> copy = copySharedGraph(s.root.get(), osg::CopyOp::DEEP_COPY_NODES);
    ASSERT_NE(copy.get(), s.root.get());
    osg::Group* root = copy->asGroup();
    ASSERT_NE(root, nullptr);
    EXPECT_NE(root->getChild(0), s.root->getChild(0));
    EXPECT_EQ(root->getStateSet(), s.root->getStateSet());
    expectSameCounts(s.root.get(), copy.get(), "nodes only");
}

TEST(GraphCopy, FollowedNodesAreTheirCopiesInTheCopiedGraph) {
    Scene s = makeScene();
    osg::Node* third = s.root->getChild(3);  // "copy3", over the shared ball
    osg::ref_ptr<osg::Group> elsewhere = new osg::Group;
    const std::vector<const osg::Node*> follow = {third, s.ball.get(), s.root.get(), elsewhere.get(), nullptr};
    std::vector<osg::ref_ptr<osg::Node>> followed;
    osg::ref_ptr<osg::Node> copy = copySharedGraph(s.root.get(), kEditableCopyFlags, follow, followed);
    ASSERT_EQ(followed.size(), follow.size());
    osg::Group* root = copy->asGroup();
    ASSERT_NE(root, nullptr);
    EXPECT_EQ(followed[0].get(), root->getChild(3));
    EXPECT_EQ(followed[0]->getName(), "copy3");
    // The shared Geode's one copy, under every copied transform of it.
    ASSERT_TRUE(followed[1].valid());
    EXPECT_NE(followed[1].get(), s.ball.get());
    EXPECT_EQ(followed[1].get(), root->getChild(0)->asGroup()->getChild(0));
    EXPECT_EQ(followed[1].get(), root->getChild(5)->asGroup()->getChild(0));
    EXPECT_EQ(followed[2].get(), copy.get());  // the root, cloned outside the memo
    EXPECT_FALSE(followed[3].valid()) << "a node outside the graph has no copy";
    EXPECT_FALSE(followed[4].valid());
}

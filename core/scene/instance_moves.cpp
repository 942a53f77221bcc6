#include "core/scene/instance_moves.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <osg/Billboard>
#include <osg/Geometry>
#include <osg/LightSource>
#include <osg/NodeVisitor>

#include "core/scene/extract.h"
#include "core/scene/extract_text.h"
#include "core/scene/home_camera.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

/// The node kinds whose extraction depends on nothing but their children and
/// the matrices above them.
bool plainNode(const osg::Node& n) {
    if (std::strcmp(n.libraryName(), "osg") != 0) return false;
    const char* c = n.className();
    return !std::strcmp(c, "Group") || !std::strcmp(c, "Geode") || !std::strcmp(c, "MatrixTransform") ||
           !std::strcmp(c, "PositionAttitudeTransform") || !std::strcmp(c, "Switch");
}

/// The first thing below (and at) the edited node that a moved matrix
/// affects beyond instance transforms ("" when none).
class SubtreeCheck : public osg::NodeVisitor {
public:
    SubtreeCheck() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
    std::string why;
    void apply(osg::Node& n) override {
        if (!why.empty()) return;
        if (n.getUpdateCallback()) {
            why = "an update callback on \"" + n.getName() + "\"";
            return;
        }
        if (!plainNode(n)) {
            why = std::string("a ") + n.libraryName() + "::" + n.className() + " below the node";
            return;
        }
        traverse(n);
    }
    void apply(osg::Drawable& d) override {
        if (!why.empty()) return;
        if (!d.asGeometry() || std::strcmp(d.className(), "Geometry") != 0)
            why = std::string("a ") + d.libraryName() + "::" + d.className() + " below the node";
        else if (d.getUpdateCallback())
            why = "an update callback on a drawable";
    }
};

/// Whether extraction anywhere in the graph reads the view (the camera):
/// billboards, traced text, lights in an absolute frame.
class ReadsView : public osg::NodeVisitor {
public:
    ReadsView() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
    bool found = false;
    void apply(osg::Billboard&) override { found = true; }
    void apply(osg::LightSource& ls) override {
        if (!lightSourceIsRelative(ls)) found = true;
        if (!found) traverse(ls);
    }
    void apply(osg::Drawable& d) override { found |= isTracedText(d); }
    void apply(osg::Node& n) override {
        if (!found) traverse(n);
    }
};

bool onPath(const osg::NodePath& path, const osg::Node* n) {
    return std::find(path.begin(), path.end(), n) != path.end();
}

}  // namespace

bool moveInstances(const RenderScene& scene, const SceneGraphBinding& graph, const osg::Transform& edited,
                   const ExtractOptions& options, RenderScene& out, std::string& why) {
    if (!scene.instancing || scene.instances.empty()) {
        why = "the scene has no instances";
        return false;
    }
    if (!graph.root || graph.drawables.size() != scene.drawables.size()) {
        why = "no graph binding for the scene";
        return false;
    }
    {
        SubtreeCheck check;
        const_cast<osg::Transform&>(edited).accept(check);
        if (!check.why.empty()) {
            why = check.why;
            return false;
        }
    }
    // Every drawable extracted through the node must be an instance.
    std::vector<uint32_t> moved;  // instances below the node
    for (size_t i = 0; i < graph.drawables.size(); ++i) {
        if (!onPath(graph.drawables[i].nodePath, &edited)) continue;
        const DrawableRecord& rec = scene.drawables[i];
        if (rec.instance == DrawableRecord::kNotInstanced) {
            why = "flattened geometry below the node (" + rec.pathString() + ")";
            return false;
        }
        moved.push_back(rec.instance);
    }

    // The bound, the scene frame and the home camera, as extractScene derives them.
    const osg::BoundingSphere& bs = graph.root->getBound();
    if (!bs.valid()) {
        why = "the scene's bound is not valid";
        return false;
    }
    const osg::Vec3d c = bs.center();
    Vec3d origin;
    if (std::isfinite(c.length()) && std::isfinite(bs.radius()) && c.length() > 16.0 * double(bs.radius()) &&
        c.length() > 1e3)
        origin = {std::round(c.x()), std::round(c.y()), std::round(c.z())};
    if (origin != scene.origin) {
        why = "the scene frame's origin moves";
        return false;
    }
    const Vec3 boundCenter = (Vec3d{c.x(), c.y(), c.z()} - origin).toFloat();
    const float boundRadius = float(bs.radius());
    const float aspect = float(options.width) / float(options.height);
    const CameraDef camera = applyOverride(homeCamera(boundCenter, boundRadius, aspect), options.camera, origin);
    const bool cameraMoved = !(camera.eye == scene.camera.eye) || !(camera.center == scene.camera.center) ||
                             !(camera.up == scene.camera.up) || camera.fovyDeg != scene.camera.fovyDeg;
    if (cameraMoved) {
        if (!(isFinite(camera.eye) && isFinite(camera.center) && isFinite(camera.up)) ||
            !(length(camera.center - camera.eye) > 0.f)) {
            why = "the home camera becomes degenerate";
            return false;
        }
        ReadsView view;
        graph.root->accept(view);
        if (view.found || !scene.widePrims.empty() || !scene.texCoords.empty()) {
            why = "the home camera moves and the extraction reads the view";
            return false;
        }
    }

    // The new matrices, each as extraction computes it (addInstance).
    struct NewMatrix {
        uint32_t instance;
        osg::Matrixd toWorld, inverse;
    };
    std::vector<NewMatrix> matrices;
    matrices.reserve(moved.size());
    std::map<uint32_t, std::pair<Vec3d, Vec3d>> boxes;  // object-space box per prototype
    for (uint32_t i : moved) {
        const InstanceRecord& in = scene.instances[i];
        const osg::Matrixd m = osg::computeLocalToWorld(graph.drawables[in.drawable].nodePath);
        const double* e = m.ptr();
        if (const char* refusal = instanceMatrixRefusal(e, origin)) {  // extraction flattens such a path
            why = std::string("a new matrix ") + refusal;
            return false;
        }
        auto box = boxes.find(in.prototype);
        if (box == boxes.end()) {
            const Prototype& pr = scene.prototypes[in.prototype];
            Vec3d lo{1e308, 1e308, 1e308}, hi{-1e308, -1e308, -1e308};
            for (uint32_t v = pr.firstVertex; v < pr.firstVertex + pr.vertexCount; ++v) {
                const Vec3d& l = scene.protoPositions[v];
                lo = {std::min(lo.x, l.x), std::min(lo.y, l.y), std::min(lo.z, l.z)};
                hi = {std::max(hi.x, l.x), std::max(hi.y, l.y), std::max(hi.z, l.z)};
            }
            box = boxes.emplace(in.prototype, std::make_pair(lo, hi)).first;
        }
        for (int k = 0; k < 8; ++k) {
            const Vec3d& lo = box->second.first;
            const Vec3d& hi = box->second.second;
            const Vec3d corner{k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z};
            if (!isFinite(instancePoint(affinePart(e).data(), corner, origin))) {
                why = "vertices are not finite after the new matrix";  // extraction says where
                return false;
            }
        }
        matrices.push_back({i, m, osg::Matrixd::inverse(m)});
    }

    out = scene;
    for (const NewMatrix& nm : matrices) {  // as extraction's addInstance: the hits work GL's length out
        const InstanceRecord& in = scene.instances[nm.instance];
        if (!instanceNormalsUnit(nm.toWorld.ptr(), scene.materials[in.material].normals,
                                 scene.prototypes[in.prototype].unitNormals))
            out.features.scaledNormals = true;
    }
    // A new matrix array: the old one stays with `scene` and the accelerators built over it.
    auto toWorld = std::make_shared<std::vector<AffineMatrix>>(*scene.instanceToWorld);
    for (const NewMatrix& nm : matrices) {
        (*toWorld)[nm.instance] = affinePart(nm.toWorld.ptr());
        linearPart(nm.inverse.ptr(), out.instances[nm.instance].inverse);
    }
    out.instanceToWorld = std::move(toWorld);
    out.boundCenter = boundCenter;
    out.boundRadius = boundRadius;
    out.camera = camera;
    for (Light& l : out.lights)
        if (l.headlight) l.direction = normalize(camera.eye - camera.center);
    why.clear();
    return true;
}

}  // namespace specula

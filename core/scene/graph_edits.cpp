#include "core/scene/graph_edits.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <osg/Geometry>
#include <osg/Group>
#include <osg/KdTree>
#include <osg/MatrixTransform>
#include <osg/NodeVisitor>
#include <osg/PositionAttitudeTransform>
#include <osg/TriangleIndexFunctor>
#include <osg/UserDataContainer>
#include <osg/ValueObject>
#include <osgDB/FileNameUtils>
#include <osgDB/WriteFile>

#include "core/base/error.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"

namespace specula {

namespace {

class LightFinder : public osg::NodeVisitor {
public:
    LightFinder() : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN) {}
    void apply(osg::LightSource& ls) override {
        LightNode n;
        n.source = &ls;
        n.path = getNodePath();
        n.pathString = nodePathString(n.path);
        lights.push_back(n);
        traverse(ls);
    }
    std::vector<LightNode> lights;
};

/// Same rule as extraction: a parent's OVERRIDE wins unless the child is PROTECTED.
bool childWins(bool parentSet, unsigned parentFlags, unsigned childFlags) {
    if (!parentSet) return true;
    return !(parentFlags & osg::StateAttribute::OVERRIDE) || (childFlags & osg::StateAttribute::PROTECTED);
}

struct CountFunctor {
    size_t* n = nullptr;
    void operator()(unsigned, unsigned, unsigned) { ++*n; }
};

class TriangleCounter : public osg::NodeVisitor {
public:
    TriangleCounter() : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN) {}
    void apply(osg::Drawable& d) override {
        osg::Geometry* g = d.asGeometry();
        if (!g) return;
        osg::TriangleIndexFunctor<CountFunctor> f;
        f.n = &count;
        for (unsigned i = 0; i < g->getNumPrimitiveSets(); ++i) g->getPrimitiveSet(i)->accept(f);
    }
    size_t count = 0;
};

const char* kPrefix = "Photorealism: Material.";

}  // namespace

std::vector<LightNode> findLights(osg::Node* root) {
    if (!root) return {};
    LightFinder f;
    root->accept(f);
    return f.lights;
}

bool lightEnabledAtRoot(osg::Node* root, int lightNum) {
    const osg::StateSet* ss = root ? root->getStateSet() : nullptr;
    if (!ss) return false;
    osg::StateAttribute::GLModeValue v = ss->getMode(GL_LIGHT0 + lightNum);
    return (v & osg::StateAttribute::ON) != 0 && !(v & osg::StateAttribute::INHERIT);
}

void setLightEnabledAtRoot(osg::Node* root, int lightNum, bool on) {
    if (!root) return;
    osg::StateSet* ss = root->getOrCreateStateSet();
    ss->setMode(GL_LIGHT0 + lightNum,
                on ? osg::StateAttribute::ON : (osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE));
}

osg::LightSource* addLight(osg::Node* root, const osg::Vec4& position) {
    osg::Group* group = root ? root->asGroup() : nullptr;
    if (!group)
        throw Error(std::string("cannot add a light: the scene's root is ") + (root ? root->className() : "missing") +
                    ", not a group");
    bool used[kMaxGlLights] = {};
    for (const LightNode& l : findLights(root)) {
        int n = l.source->getLight() ? l.source->getLight()->getLightNum() : -1;
        if (n >= 0 && n < kMaxGlLights) used[n] = true;
    }
    // Light 0 last: it is the viewer's headlight when the scene has none.
    int num = -1;
    for (int i = 1; i < kMaxGlLights && num < 0; ++i)
        if (!used[i]) num = i;
    if (num < 0 && !used[0]) num = 0;
    if (num < 0) throw Error("cannot add a light: all 8 GL lights are in use");
    osg::ref_ptr<osg::LightSource> ls = new osg::LightSource;
    ls->setName("Light" + std::to_string(num) + ".added");
    ls->setCullingActive(false);
    osg::Light* light = ls->getLight();
    light->setLightNum(num);
    light->setPosition(position);
    light->setAmbient({0, 0, 0, 1});
    light->setDiffuse({0.5f, 0.5f, 0.5f, 1});
    light->setSpecular({0.5f, 0.5f, 0.5f, 1});
    group->addChild(ls);
    setLightEnabledAtRoot(root, num, true);
    return ls.get();
}

void removeLight(osg::Node* root, osg::LightSource* source) {
    if (!source) return;
    osg::ref_ptr<osg::LightSource> keep = source;
    int num = source->getLight() ? source->getLight()->getLightNum() : -1;
    while (source->getNumParents() > 0) source->getParent(0)->removeChild(source);
    if (num < 0 || !root) return;
    for (const LightNode& l : findLights(root))
        if (l.source->getLight() && l.source->getLight()->getLightNum() == num) return;
    if (osg::StateSet* ss = root->getStateSet()) ss->removeMode(GL_LIGHT0 + num);
}

MaterialSlot effectiveMaterial(const osg::NodePath& path) {
    MaterialSlot slot;
    bool set = false;
    unsigned flags = 0;
    for (osg::Node* n : path) {
        const osg::StateSet* ss = n->getStateSet();
        if (!ss) continue;
        const osg::StateSet::RefAttributePair* p = ss->getAttributePair(osg::StateAttribute::MATERIAL);
        if (!p || !p->first.valid()) continue;
        if (!childWins(set, flags, p->second)) {
            slot.overridden = true;
            continue;
        }
        slot.material = const_cast<osg::Material*>(dynamic_cast<const osg::Material*>(p->first.get()));
        slot.owner = n;
        flags = p->second;
        set = true;
        slot.overridden = false;
    }
    return slot;
}

osg::Material* addMaterial(const osg::NodePath& path) {
    if (path.empty()) return nullptr;
    MaterialSlot current = effectiveMaterial(path);
    osg::ref_ptr<osg::Material> m;
    if (current.material) {
        m = static_cast<osg::Material*>(current.material->clone(osg::CopyOp::SHALLOW_COPY));
    } else {
        m = new osg::Material;
        m->setColorMode(osg::Material::AMBIENT_AND_DIFFUSE);
    }
    path.back()->getOrCreateStateSet()->setAttribute(m.get(), osg::StateAttribute::ON);
    return m.get();
}

std::string photorealismKey(const std::string& text) {
    size_t b = text.find_first_not_of(" \t");
    if (b == std::string::npos || text.compare(b, 12, "Photorealism") != 0) return "";
    size_t m = text.find("Material.", b);
    if (m == std::string::npos) return "";
    size_t k = m + 9;
    size_t e = text.find_first_of(" \t", k);
    return text.substr(k, e == std::string::npos ? std::string::npos : e - k);
}

bool removePhotorealismValue(osg::Object& object, const std::string& key) {
    osg::UserDataContainer* udc = object.getUserDataContainer();
    if (!udc) return false;
    bool removed = false;
    osg::UserDataContainer::DescriptionList& d = udc->getDescriptions();
    for (auto it = d.begin(); it != d.end();) {
        if (photorealismKey(*it) == key) {
            it = d.erase(it);
            removed = true;
        } else {
            ++it;
        }
    }
    for (unsigned i = udc->getNumUserObjects(); i-- > 0;) {
        auto* sv = dynamic_cast<osg::StringValueObject*>(udc->getUserObject(i));
        if (!sv) continue;
        if (photorealismKey(sv->getValue()) == key || photorealismKey(sv->getName() + " " + sv->getValue()) == key) {
            udc->removeUserObject(i);
            removed = true;
        }
    }
    return removed;
}

void setPhotorealismValue(osg::Object& object, const std::string& key, const std::string& values) {
    removePhotorealismValue(object, key);
    object.getOrCreateUserDataContainer()->addDescription(kPrefix + key + " " + values);
}

namespace {

/// Takes the osg::KdTree shapes off every drawable for as long as it lives:
/// the kdtree accelerator attaches them to trace, they are not scene content.
class KdTreesRemoved : public osg::NodeVisitor {
public:
    explicit KdTreesRemoved(osg::Node* root) : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) { root->accept(*this); }
    ~KdTreesRemoved() override {
        for (auto& [d, shape] : m_taken) d->setShape(shape.get());
    }
    void apply(osg::Drawable& d) override {
        if (dynamic_cast<osg::KdTree*>(d.getShape())) {
            m_taken.emplace_back(&d, d.getShape());
            d.setShape(nullptr);
        }
    }

private:
    std::vector<std::pair<osg::ref_ptr<osg::Drawable>, osg::ref_ptr<osg::Shape>>> m_taken;
};

}  // namespace

void saveSceneAtomic(osg::Node* root, const std::string& path) {
    if (!root) throw Error(path + ": nothing to save (no scene loaded)");
    if (osgDB::getLowerCaseFileExtension(path) != "osgt")
        throw Error(path + ": the workbench saves scenes as .osgt (other writers lose data)");
    std::string dir = osgDB::getFilePath(path);
    std::string tmp = (dir.empty() ? std::string() : dir + "/") + "." + osgDB::getSimpleFileName(path) + ".tmp" +
                      std::to_string(getpid()) + ".osgt";
    bool written;
    {
        KdTreesRemoved noKdTrees(root);
        {
            std::lock_guard<std::recursive_mutex> osgDb(osgDbMutex());  // see core/scene/loader.h
            written = osgDB::writeNodeFile(*root, tmp);
        }
    }
    if (!written) {
        std::remove(tmp.c_str());
        throw Error(path + ": could not write the scene (osgDB's .osgt writer failed; is the folder writable?)");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw Error(path + ": could not replace the file (rename failed)");
    }
}

size_t countTriangles(osg::Node* node) {
    if (!node) return 0;
    TriangleCounter c;
    node->accept(c);
    return c.count;
}

namespace {

std::string transformName(const osg::Node& n) {
    return std::string(n.className()) + " \"" + n.getName() + "\"";
}

double maxAbs(const osg::Matrixd& m) {
    double a = 0;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) a = std::max(a, std::fabs(m(r, c)));
    return a;
}

/// Equal to a few ulps of the matrix's largest element (what a compose of
/// decomposed parts gives back for an S * R * T matrix).
bool nearlyEqual(const osg::Matrixd& a, const osg::Matrixd& b) {
    const double tol = 1e-9 * std::max(1.0, std::max(maxAbs(a), maxAbs(b)));
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (!(std::fabs(a(r, c) - b(r, c)) <= tol)) return false;
    return true;
}

}  // namespace

bool isEditableTransform(const osg::Node* node) {
    return dynamic_cast<const osg::MatrixTransform*>(node) || dynamic_cast<const osg::PositionAttitudeTransform*>(node);
}

osg::Transform* nearestEditableTransform(const osg::NodePath& path, osg::NodePath* pathToIt) {
    for (size_t i = path.size(); i-- > 0;)
        if (isEditableTransform(path[i])) {
            if (pathToIt) pathToIt->assign(path.begin(), path.begin() + long(i) + 1);
            return path[i]->asTransform();
        }
    if (pathToIt) pathToIt->clear();
    return nullptr;
}

osg::Matrixd localMatrix(const osg::Transform& t) {
    osg::Matrixd m;  // identity: the parent's part of the product drops out
    t.computeLocalToWorldMatrix(m, nullptr);
    return m;
}

osg::Matrixd composeTransform(const TransformParts& p) {
    return osg::Matrixd::scale(p.scale) * osg::Matrixd::rotate(p.rotation) * osg::Matrixd::translate(p.translation);
}

bool decomposeTransform(const osg::Matrixd& m, TransformParts& out) {
    osg::Vec3d t, s;
    osg::Quat r, so;
    m.decompose(t, r, s, so);
    TransformParts p;
    p.translation = t;
    p.rotation = r;
    p.scale = s;
    if (!nearlyEqual(composeTransform(p), m)) return false;
    out = p;
    return true;
}

osg::Quat rotationFromEuler(const osg::Vec3d& d) {
    return osg::Quat(osg::DegreesToRadians(d.x()), osg::X_AXIS, osg::DegreesToRadians(d.y()), osg::Y_AXIS,
                     osg::DegreesToRadians(d.z()), osg::Z_AXIS);
}

osg::Vec3d eulerFromRotation(const osg::Quat& q) {
    // Row vectors: the matrix is Rx * Ry * Rz, the column-vector Rz * Ry * Rx transposed.
    const osg::Matrixd r(q);
    const double sy = std::max(-1.0, std::min(1.0, -r(0, 2)));
    double x, z;
    const double y = std::asin(sy);
    if (std::fabs(sy) < 1 - 1e-12) {
        x = std::atan2(r(1, 2), r(2, 2));
        z = std::atan2(r(0, 1), r(0, 0));
    } else {  // gimbal lock: X and Z turn about the same axis; all of it in Z
        x = 0;
        z = std::atan2(-r(1, 0), r(1, 1));
    }
    return {osg::RadiansToDegrees(x), osg::RadiansToDegrees(y), osg::RadiansToDegrees(z)};
}

void checkTransformParts(const osg::Node& node, const TransformParts& p) {
    const std::string name = transformName(node);
    const char* axes = "xyz";
    auto problem = [&](const char* part, int i, double v, const char* why) {
        char value[32];
        std::snprintf(value, sizeof value, "%g", v);
        throw Error(name + ": " + part + " " + axes[i] + " is " + value + why + "; the transform is unchanged");
    };
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(p.translation[i])) problem("translation", i, p.translation[i], ", not a finite number");
        if (!std::isfinite(p.scale[i])) problem("scale", i, p.scale[i], ", not a finite number");
        if (p.scale[i] == 0) problem("scale", i, 0, ": a scale of 0 flattens the subtree");
    }
    for (int i = 0; i < 4; ++i)
        if (!std::isfinite(p.rotation[i]))
            throw Error(name +
                        ": the rotation is not a finite number (an angle or axis is NaN or infinite); the transform "
                        "is unchanged");
}

void validateTransformEdit(const TransformEdit& e) {
    if (!e.node) throw Error("transform edit: no node given");
    const std::string name = transformName(*e.node);
    if (!isEditableTransform(e.node.get()))
        throw Error(name + ": only a MatrixTransform or a PositionAttitudeTransform can be moved here");
    const osg::Matrixd& m = e.matrix;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (!std::isfinite(m(r, c)))
                throw Error(name + ": matrix element (" + std::to_string(r) + ", " + std::to_string(c) + ") is " +
                            std::to_string(m(r, c)) + ", not a finite number; the transform is unchanged");
    if (m(0, 3) != 0 || m(1, 3) != 0 || m(2, 3) != 0 || m(3, 3) != 1)
        throw Error(name + ": the matrix is projective (its last column is not 0 0 0 1); the transform is unchanged");
    double rows[3];
    for (int r = 0; r < 3; ++r) rows[r] = std::sqrt(m(r, 0) * m(r, 0) + m(r, 1) * m(r, 1) + m(r, 2) * m(r, 2));
    const double det = m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) -
                       m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
                       m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
    if (!(std::fabs(det) > 1e-12 * rows[0] * rows[1] * rows[2]) || rows[0] == 0 || rows[1] == 0 || rows[2] == 0)
        throw Error(name +
                    ": the matrix is singular (a scale of 0 flattens the subtree, which could not be "
                    "undone by another edit); the transform is unchanged");
    if (auto* pat = dynamic_cast<const osg::PositionAttitudeTransform*>(e.node.get())) {
        TransformParts p;
        if (!decomposeTransform(osg::Matrixd::translate(pat->getPivotPoint()) * m, p))
            throw Error(name +
                        ": a PositionAttitudeTransform holds scale, rotation and position only, not this "
                        "sheared matrix; the transform is unchanged");
    }
}

void applyTransformEdit(const TransformEdit& e) {
    validateTransformEdit(e);
    if (auto* mt = dynamic_cast<osg::MatrixTransform*>(e.node.get())) {
        mt->setMatrix(e.matrix);
    } else if (auto* pat = dynamic_cast<osg::PositionAttitudeTransform*>(e.node.get())) {
        // L = T(-pivot) * S * R * T(position): the pivot stays, the rest comes from M.
        TransformParts p;
        decomposeTransform(osg::Matrixd::translate(pat->getPivotPoint()) * e.matrix, p);
        pat->setScale(p.scale);
        pat->setAttitude(p.rotation);
        pat->setPosition(p.translation);
    }
}

osg::Matrixd translatedInWorld(const osg::NodePath& path, const osg::Matrixd& local, const osg::Vec3d& d) {
    const osg::Transform* t = path.empty() ? nullptr : path.back()->asTransform();
    if (!t) return local * osg::Matrixd::translate(d);
    if (t->getReferenceFrame() != osg::Transform::RELATIVE_RF) return local * osg::Matrixd::translate(d);
    // World = local * parent; moving the world by d: local' = local * parent * T(d) * parent^-1.
    const osg::Matrixd parent = osg::computeLocalToWorld(osg::NodePath(path.begin(), path.end() - 1));
    return local * parent * osg::Matrixd::translate(d) * osg::Matrixd::inverse(parent);
}

}  // namespace specula

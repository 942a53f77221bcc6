#include "core/scene/graph_checks.h"

#include <mutex>
#include <osg/Group>
#include <unordered_set>
#include <vector>

#include "core/base/error.h"

namespace specula {

std::string nodePathString(const osg::NodePath& path, std::vector<uint32_t>* nameEnds) {
    std::string s;
    for (size_t i = 0; i < path.size(); ++i) {
        const osg::Node* n = path[i];
        if (i > 0) s += '/';
        s += nodeName(*n);
        if (nameEnds) nameEnds->push_back(uint32_t(s.size()));
    }
    return s;
}

std::string nodeName(const osg::Node& n) {
    return n.getName().empty() ? std::string("[") + n.className() + "]" : n.getName();
}

namespace {

/// Graphs refused because a texture's image reference names an object of
/// another type. OSG's reader has already called Image::addClient through
/// that pointer (writing into the other object), and destroying the graph
/// would run Texture's destructor, which calls removeClient and a virtual of
/// Image through it again: so such a graph is never destroyed but kept here,
/// reachable, for the rest of the process (a corrupt file costs its size,
/// once per load; a crash would cost the session).
std::vector<osg::ref_ptr<osg::Node>>& corruptGraphs() {
    // Never destroyed either (a static vector's destructor at exit would
    // drop the references, and LeakSanitizer, which checks after the static
    // destructors, would then see the graphs' cycle unreachable).
    static auto* kept = new std::vector<osg::ref_ptr<osg::Node>>;
    return *kept;
}
std::mutex& corruptGraphsMutex() {
    static std::mutex m;
    return m;
}

/// The first texture image of `ss` that is not an osg::Image, as
/// "a <class>", or empty. Looked at as the osg::Object it surely is (single
/// inheritance puts the Object at offset 0), so nothing is called through
/// the possibly mistyped Image pointer.
std::string mistypedTextureImage(const osg::StateSet* ss) {
    std::string what;
    forEachTextureImage(ss, [&](const osg::Image* img) {
        const osg::Object* asObject = reinterpret_cast<const osg::Object*>(img);
        if (!dynamic_cast<const osg::Image*>(asObject)) what = "a " + std::string(asObject->className());
        return what.empty();
    });
    return what;
}

}  // namespace

void checkGraphStructure(osg::Node* root, const std::string& file) {
    if (!root) return;
    struct Frame {
        osg::Group* group;
        unsigned next;
    };
    std::vector<Frame> stack;
    std::unordered_set<const osg::Node*> onPath;
    size_t instances = 1;
    std::string cycle;  // the first cycle found
    auto where = [&](osg::Node* last) {
        osg::NodePath p;
        for (const Frame& f : stack) p.push_back(f.group);
        p.push_back(last);
        return file + ": " + nodePathString(p);
    };
    auto enter = [&](osg::Node* n) {
        if (osg::Group* g = n->asGroup()) {
            stack.push_back({g, 0});
            onPath.insert(g);
        }
    };
    std::string mistyped;  // the first texture image that is not an image
    auto checkImages = [&](osg::Node* n) {
        if (!mistyped.empty()) return;
        std::string what = mistypedTextureImage(n->getStateSet());
        if (!what.empty())
            mistyped = where(n) + ": its texture's image refers to " + what +
                       ", not an image (a corrupt object reference in the file)";
    };
    checkImages(root);
    enter(root);
    while (!stack.empty()) {
        Frame& f = stack.back();
        if (f.next >= f.group->getNumChildren()) {
            onPath.erase(f.group);
            stack.pop_back();
            continue;
        }
        osg::Node* child = f.group->getChild(f.next++);
        if (!child) continue;
        if (onPath.count(child)) {
            // Reference counts never free a cycle: cut every back edge, so
            // the refused graph is released, then say where the first was.
            if (cycle.empty())
                cycle = where(child) + ": this " + std::string(child->className()) +
                        " contains itself (the file's object references form a cycle)";
            f.group->removeChild(--f.next);
            continue;
        }
        if (stack.size() >= kMaxGraphDepth)
            throw Error(where(child) + ": nodes are nested more than " + std::to_string(kMaxGraphDepth) + " deep");
        if (++instances > kMaxGraphInstances)
            throw Error(file + ": the graph's shared subgraphs expand to more than " +
                        std::to_string(kMaxGraphInstances) + " node instances");
        checkImages(child);
        enter(child);
    }
    if (!mistyped.empty()) {
        std::lock_guard<std::mutex> lock(corruptGraphsMutex());
        corruptGraphs().push_back(root);
        throw Error(mistyped);
    }
    if (!cycle.empty()) throw Error(cycle);
}

}  // namespace specula

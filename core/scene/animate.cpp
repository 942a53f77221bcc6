// Simulation time (core/scene/animate.h): the viewer's update traversal run
// over a graph at chosen frame stamps.
#include "core/scene/animate.h"

#include <cmath>
#include <map>
#include <mutex>
#include <osg/Drawable>
#include <osg/FrameStamp>
#include <osg/NodeVisitor>
#include <osg/Sequence>
#include <osg/observer_ptr>
#include <osgUtil/UpdateVisitor>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/scene/graph_checks.h"

namespace specula {

namespace {

struct Posed {
    osg::observer_ptr<osg::Node> node;  // the map's key may be reused by a new graph
    double time = -1;
    unsigned frame = 0;
    bool stepped = false;
    /// The Sequences running when the graph was first posed: restarted to go back in time.
    std::vector<osg::observer_ptr<osg::Sequence>> started;
};

std::mutex& posedMutex() {
    static std::mutex m;
    return m;
}
std::map<const osg::Node*, Posed>& posedGraphs() {
    static std::map<const osg::Node*, Posed> m;
    return m;
}

/// What the map knows of `root`; a fresh entry when it is new (or its address was reused).
Posed& entryFor(osg::Node* root) {
    auto& m = posedGraphs();
    for (auto it = m.begin(); it != m.end();) it = it->second.node.valid() ? std::next(it) : m.erase(it);
    Posed& p = m[root];
    osg::ref_ptr<osg::Node> alive;
    if (!p.node.lock(alive) || alive.get() != root) p = Posed{root};
    return p;
}

/// One frame of osgViewer::Viewer: advance() stamps the frame, updateTraversal()
/// sends an UpdateVisitor over the scene with it. Reference time = simulation
/// time, as a viewer that runs frame() with USE_REFERENCE_TIME has them.
void runFrame(osg::Node* root, unsigned frame, double t) {
    osg::ref_ptr<osg::FrameStamp> stamp = new osg::FrameStamp;
    stamp->setFrameNumber(frame);
    stamp->setReferenceTime(t);
    stamp->setSimulationTime(t);
    osg::ref_ptr<osgUtil::UpdateVisitor> uv = new osgUtil::UpdateVisitor;
    uv->setFrameStamp(stamp.get());
    uv->setTraversalNumber(frame);
    root->accept(*uv);
}

bool isParticleObject(const osg::Object& o) {
    return std::string(o.libraryName()) == "osgParticle";
}

/// The Sequences of a graph: each moves on by at most one child per update
/// traversal. (osgParticle integrates over time too, but in the cull
/// traversal, which posing does not run: docs/rendering-model.md.)
class TimeDependence : public osg::NodeVisitor {
public:
    TimeDependence() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
    std::vector<osg::Sequence*> sequences;
    bool found() const { return !sequences.empty(); }
    void apply(osg::Sequence& s) override {
        sequences.push_back(&s);
        traverse(s);
    }
};

/// Puts the Sequences back at their start, as the first frame found them.
void restartSequences(Posed& p) {
    for (auto& s : p.started) {
        osg::ref_ptr<osg::Sequence> seq;
        if (!s.lock(seq)) continue;
        float speed = 1;
        int reps = -1;
        seq->getDuration(speed, reps);
        seq->setDuration(speed, reps);  // the repeats left, back to all
        seq->setMode(osg::Sequence::START);
    }
}

/// Frames on the 60 Hz grid after p.time up to `seconds`.
void stepTo(osg::Node* root, Posed& p, double seconds) {
    // A 60 Hz viewer's frames: at time T it shows the last frame stamped at
    // or before T, so the steps stop at the grid point at or below T (the
    // same frames whichever times the graph was posed at on the way).
    const double eps = 1e-9;
    long last = long(std::floor(seconds / kSimulationStep + eps));
    long k = long(std::floor(p.time / kSimulationStep + eps)) + 1;
    for (; k <= last; ++k) runFrame(root, ++p.frame, double(k) * kSimulationStep);
    p.time = seconds;
}

class ParticleFinder : public osg::NodeVisitor {
public:
    explicit ParticleFinder(std::vector<std::string>& out) : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN), m_out(out) {}
    void apply(osg::Drawable& d) override {
        if (!isParticleObject(d) || d.asGeometry()) return;
        osg::NodePath p = getNodePath();
        m_out.push_back(nodePathString(p) + ": not traced: a particle system (" + d.libraryName() +
                        "::" + d.className() + "); the GL view draws its particles, the tracer does not");
    }

private:
    std::vector<std::string>& m_out;
};

}  // namespace

bool integratesOverTime(osg::Node* root) {
    if (!root) return false;
    TimeDependence v;
    root->accept(v);
    return v.found();
}

double posedTime(const osg::Node* root) {
    std::lock_guard<std::mutex> lock(posedMutex());
    auto& m = posedGraphs();
    auto it = m.find(root);
    osg::ref_ptr<osg::Node> alive;
    if (it == m.end() || !it->second.node.lock(alive) || alive.get() != root) return -1;
    return it->second.time;
}

void poseSceneAtTime(osg::Node* root, double seconds) {
    if (!root) return;
    if (!(seconds >= 0)) seconds = 0;
    // A stepped graph runs a frame per 1/60 s: beyond the limit the frame
    // count leaves the range of a long (and the steps would never end).
    if (seconds > kMaxSimulationTime)
        throw Error("time: " + std::to_string(seconds) + " s is beyond the longest simulation time, " +
                    std::to_string(long(kMaxSimulationTime)) + " s");
    std::lock_guard<std::mutex> lock(posedMutex());
    Posed& p = entryFor(root);
    const bool first = p.time < 0;
    if (first) {
        TimeDependence v;
        root->accept(v);
        p.stepped = v.found();
        for (osg::Sequence* s : v.sequences)
            if (s->getMode() == osg::Sequence::START) p.started.emplace_back(s);
        runFrame(root, ++p.frame, 0.0);
        p.time = 0;
    }
    if (seconds == p.time) return;
    if (!p.stepped) {
        // Time-absolute callbacks need only the frame at that time.
        runFrame(root, ++p.frame, seconds);
        p.time = seconds;
        return;
    }
    if (seconds < p.time) {
        // Sequences start over, and the frames run again from 0.
        restartSequences(p);
        runFrame(root, ++p.frame, 0.0);
        p.time = 0;
    }
    stepTo(root, p, seconds);
}

void listUntracedParticleSystems(osg::Node* root, std::vector<std::string>& warnings) {
    if (!root) return;
    ParticleFinder f(warnings);
    root->accept(f);
}

}  // namespace specula

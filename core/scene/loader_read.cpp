// The osgDB read itself, in whichever process reads (the worker, or this
// one with SPECULA_LOAD_IN_PROCESS=1): the reference policy between osgDB
// and every file the scene names, the texel budget on images (from their
// header, before a plugin decodes them, and on those embedded), the graph
// checks, and nested scene files read now under the same policy.
#include <OpenImageIO/imageio.h>
#include <sys/stat.h>

#include <algorithm>
#include <mutex>
#include <osg/Image>
#include <osg/NodeVisitor>
#include <osg/StateSet>
#include <osg/Texture>
#include <osgDB/Registry>

#include "core/base/error.h"
#include "core/scene/animate.h"
#include "core/scene/graph_checks.h"
#include "core/scene/loader_parts.h"

namespace specula::loading {

namespace {

/// Size in pixels of an image file from its header alone (OpenImageIO), or
/// false when OIIO cannot tell; nothing is decoded.
bool imageHeaderSize(const std::string& file, size_t& w, size_t& h, size_t& d) {
    auto in = OIIO::ImageInput::open(file);
    (void)OIIO::geterror();  // clear OIIO's per-thread error so it does not pile up
    if (!in) return false;
    const OIIO::ImageSpec& spec = in->spec();
    w = size_t(std::max(spec.width, 0));
    h = size_t(std::max(spec.height, 0));
    d = size_t(std::max(spec.depth, 1));
    return true;
}

/// Sits between osgDB and every file the scene refers to: the reference
/// policy (core/scene/load_policy.h) for all of them and, for images, refuses
/// those whose header says they are beyond the texel budget before any
/// plugin allocates them, and records images that could not be read.
class ImageGuard : public ReferencePolicy {
public:
    ImageGuard(size_t maxTexels, bool allowFiles, ReferenceRules rules)
        : ReferencePolicy(std::move(rules)), m_maxTexels(maxTexels), m_allowFiles(allowFiles) {}

    osgDB::ReaderWriter::ReadResult readImage(const std::string& file, const osgDB::Options* options) override {
        using RR = osgDB::ReaderWriter::ReadResult;
        if (!m_allowFiles) {
            note(m_problems, "texture image '" + file + "' not read (external files are not read here)");
            return RR(RR::FILE_NOT_HANDLED);
        }
        std::string found;
        RR refusal;
        if (!admit("image", file, options, found, refusal)) {
            // Refusals are reported with the other references (referenceProblems).
            if (refusal.status() == RR::FILE_NOT_FOUND) note(m_problems, "texture image '" + file + "' was not found");
            return refusal;
        }
        size_t w = 0, h = 0, d = 1;
        if (!found.empty() && !isRegularFile(found)) {
            note(m_problems, "texture image '" + file + "' is not a regular file; not read");
            return RR(RR::FILE_NOT_HANDLED);
        }
        if (!found.empty() && imageHeaderSize(found, w, h, d) && w * h * d > m_maxTexels) {
            std::string msg = "texture image '" + file + "' is " + std::to_string(w) + "x" + std::to_string(h) +
                              (d > 1 ? "x" + std::to_string(d) : std::string()) + ", beyond the budget of " +
                              std::to_string(m_maxTexels) + " texels; not loaded";
            note(m_refusals, msg);
            return RR(msg);
        }
        RR rr;
        {
            Reading reading(this, found);
            rr = osgDB::Registry::instance()->readImageImplementation(found, options);
        }
        record({"image", file, found, currentFile(), "", rr.getImage() ? "loaded" : "failed",
                rr.getImage() ? std::string() : readFailureText(rr)});
        if (!rr.getImage()) {
            std::string why = rr.message().empty() ? std::string() : ": " + rr.message();
            note(m_problems,
                 "texture image '" + file + "' " + (found.empty() ? "was not found" : "could not be read" + why));
        }
        return rr;
    }
    // Nested scene files (ProxyNode, PagedLOD) go through the reference
    // policy (ReferencePolicy::readNode) and are read with these options.

    std::vector<std::string> refusals() const {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_refusals;
    }
    std::vector<std::string> problems() const {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_problems;
    }

private:
    static std::string readFailureText(const RR& rr) {
        return rr.message().empty() ? "the reader could not read it" : rr.message();
    }
    static bool isRegularFile(const std::string& f) {
        struct stat st {};
        return ::stat(f.c_str(), &st) == 0 && S_ISREG(st.st_mode);
    }
    void note(std::vector<std::string>& list, const std::string& msg) {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (std::find(list.begin(), list.end(), msg) == list.end()) list.push_back(msg);
    }
    size_t m_maxTexels;
    bool m_allowFiles;
    mutable std::mutex m_mutex;
    std::vector<std::string> m_refusals, m_problems;
};

/// Finds texture images beyond the budget in a graph already read (images
/// embedded in the scene file itself never pass through ImageGuard).
class OversizeImageFinder : public osg::NodeVisitor {
public:
    explicit OversizeImageFinder(size_t maxTexels) : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN), m_maxTexels(maxTexels) {}
    void apply(osg::Node& node) override {
        check(node.getStateSet());
        traverse(node);
    }
    void apply(osg::Drawable& d) override { check(d.getStateSet()); }
    std::string found;

private:
    void check(const osg::StateSet* ss) {
        if (!found.empty()) return;
        forEachTextureImage(ss, [&](const osg::Image* img) {
            size_t n = size_t(std::max(img->s(), 0)) * size_t(std::max(img->t(), 0)) * size_t(std::max(img->r(), 1));
            if (n <= m_maxTexels) return true;
            std::string name = img->getFileName().empty() ? "<embedded>" : img->getFileName();
            found = "texture image '" + name + "' is " + std::to_string(img->s()) + "x" + std::to_string(img->t()) +
                    ", beyond the budget of " + std::to_string(m_maxTexels) + " texels";
            return false;
        });
    }
    size_t m_maxTexels;
};

/// Puts a callback on osgDB's registry for as long as it lives: plugins that
/// read without passing their options on meet the load's policy too.
struct RegistryCallbackScope {
    osg::ref_ptr<osgDB::ReadFileCallback> previous;
    explicit RegistryCallbackScope(osgDB::ReadFileCallback* cb)
        : previous(osgDB::Registry::instance()->getReadFileCallback()) {
        osgDB::Registry::instance()->setReadFileCallback(cb);
    }
    ~RegistryCallbackScope() { osgDB::Registry::instance()->setReadFileCallback(previous.get()); }
};

}  // namespace

std::string readFailure(const osgDB::ReaderWriter::ReadResult& rr) {
    std::string why = rr.message();
    if (!why.empty()) return why;
    switch (rr.status()) {
        case osgDB::ReaderWriter::ReadResult::FILE_NOT_HANDLED:
            return "the reader did not handle it";
        case osgDB::ReaderWriter::ReadResult::FILE_NOT_FOUND:
            return "file not found";
        case osgDB::ReaderWriter::ReadResult::ERROR_IN_READING_FILE:
            return "error while reading";
        default:
            return "it holds no scene graph";
    }
}

osg::ref_ptr<osg::Node> readWithOsg(const std::string& path, const LoadOptions& o, std::vector<std::string>& warnings,
                                    LoadReport& report) {
    osg::ref_ptr<ImageGuard> guard = new ImageGuard(o.maxImageTexels, true, rulesForScene(path, o.allowExternalRefs));
    osg::ref_ptr<osgDB::Options> options = new osgDB::Options;
    options->setReadFileCallback(guard.get());
    RegistryCallbackScope registryPolicy(guard.get());
    osgDB::ReaderWriter::ReadResult rr = osgDB::Registry::instance()->readNode(path, options.get());
    osg::ref_ptr<osg::Node> node = rr.getNode();
    std::vector<std::string> refused = guard->refusals();
    if (!refused.empty()) throw Error(path + ": " + refused.front());
    if (!node) throw Error(path + ": OSG could not read the scene: " + readFailure(rr));
    checkGraphStructure(node.get(), path);  // before any recursive traversal
    // ProxyNode and PagedLOD children read now, with the policy: nothing
    // downstream (the .osgb stream back, extraction, the viewer) reads files.
    node = resolveExternalChildren(node.get(), *guard, options.get(), path, report.scripts);
    checkGraphStructure(node.get(), path);
    OversizeImageFinder finder(o.maxImageTexels);
    node->accept(finder);
    refused = guard->refusals();
    if (!refused.empty()) throw Error(path + ": " + refused.front());
    if (!finder.found.empty()) throw Error(path + ": " + finder.found);
    for (const auto& p : guard->problems()) warnings.push_back(path + ": " + p);
    report.references = guard->references();
    for (const auto& p : referenceProblems(path, report.references)) warnings.push_back(p);
    // The viewer's first update traversal, here: in the worker, a callback
    // that crashes on the file's data (a morph target shorter than its base)
    // takes the worker down with a message, not the program.
    poseSceneAtTime(node.get(), 0.0);
    return node;
}

}  // namespace specula::loading

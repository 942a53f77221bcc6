#include "core/scene/load_policy.h"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <map>
#include <osg/LOD>
#include <osg/NodeVisitor>
#include <osg/PagedLOD>
#include <osg/ProxyNode>
#include <osg/ScriptEngine>
#include <osgDB/FileNameUtils>
#include <osgDB/FileUtils>
#include <osgDB/Options>
#include <osgDB/Registry>
#include <set>
#include <unordered_set>

#include "core/base/error.h"
#include "core/scene/graph_checks.h"
#include "core/scene/loader.h"

namespace specula {

namespace {

bool listed(const std::vector<std::string>& list, const std::string& ext) {
    return std::find(list.begin(), list.end(), ext) != list.end();
}

// Formats refused with a reason of their own (anything else off the
// allowlists is refused as "not a data-only format").
const std::set<std::string>& scriptFormats() {
    static const std::set<std::string> s{"lua", "js", "javascript", "py", "python", "v8", "pyc", "luac"};
    return s;
}
const std::set<std::string>& archiveFormats() {
    static const std::set<std::string> s{"tgz", "osgtgz", "tar", "gz", "zip", "osga", "bz2", "xz", "7z"};
    return s;
}
const std::set<std::string>& networkFormats() {
    static const std::set<std::string> s{"curl", "net", "http", "https", "ftp"};
    return s;
}
const std::set<std::string>& pseudoLoaders() {
    static const std::set<std::string> s{"trans",     "rot",        "scale",   "normals", "revisions", "osgviewer",
                                         "osgshadow", "osgterrain", "osgtext", "p3d",     "cfg",       "logo",
                                         "osc",       "gdal",       "ogr",     "pdf",     "svg",       "osgjs",
                                         "sgb",       "gles",       "dot",     "pov",     "tf",        "txp"};
    return s;
}

std::string refusalForExtension(const std::string& ext) {
    const std::string dotted = "'." + ext + "'";
    if (ext.empty()) return "the name has no extension, so its format cannot be checked";
    if (scriptFormats().count(ext))
        return dotted +
               " is a script format (OSG's script plugins run the file's code, with the power to start "
               "programs)";
    if (archiveFormats().count(ext))
        return dotted +
               " is an archive format; archives are not opened (OSG's tgz and osgtgz plugins unpack by "
               "running a shell command built from the file name)";
    if (networkFormats().count(ext)) return dotted + " names a network reader; Specula reads local files only";
    if (pseudoLoaders().count(ext))
        return dotted + " is a pseudo-loader or a format whose reader reaches beyond the file (refused)";
    return "no reader for " + dotted + " files among the data-only formats Specula reads";
}

/// A path component before the last that is an archive ("a.osga/b.osgt"):
/// osgDB would open the archive itself, past this policy.
std::string archiveComponent(const std::string& name) {
    size_t start = 0;
    for (size_t slash = name.find('/'); slash != std::string::npos; slash = name.find('/', start)) {
        std::string part = name.substr(start, slash - start);
        std::string ext = osgDB::getLowerCaseFileExtension(part);
        if (archiveFormats().count(ext)) return part;
        start = slash + 1;
    }
    return {};
}

std::string refusalFor(const std::string& name, const std::vector<const std::vector<std::string>*>& allowed) {
    if (osgDB::containsServerAddress(name) || name.find("://") != std::string::npos)
        return "a network address; Specula reads local files only";
    std::string archive = archiveComponent(name);
    if (!archive.empty()) return "names a file inside the archive '" + archive + "'; archives are not opened";
    std::string ext = osgDB::getLowerCaseFileExtension(name);
    for (const auto* list : allowed)
        if (listed(*list, ext)) return {};
    return refusalForExtension(ext);
}

std::string canonical(const std::string& p) {
    char buf[PATH_MAX];
    return ::realpath(p.c_str(), buf) ? std::string(buf) : std::string();
}

bool inside(const std::string& path, const std::string& root) {
    if (root == "/") return true;
    return path.size() > root.size() && path.compare(0, root.size(), root) == 0 && path[root.size()] == '/';
}

}  // namespace

const std::vector<std::string>& allowedSceneFormats() {
    // The native formats and the interchange formats whose plugins parse
    // the file and nothing else (lw/lwo: LightWave, flt: OpenFlight).
    static const std::vector<std::string> f{"osg", "osgt", "osgb", "osgx", "ive", "obj", "3ds", "ply", "stl",
                                            "dae", "iv",   "flt",  "lwo",  "lw",  "ac",  "x",   "dxf"};
    return f;
}
const std::vector<std::string>& allowedImageFormats() {
    static const std::vector<std::string> f{"png", "jpg", "jpeg", "jpe", "bmp", "tga",  "tif", "tiff",
                                            "gif", "rgb", "rgba", "sgi", "int", "inta", "bw",  "dds",
                                            "hdr", "pnm", "ppm",  "pgm", "pbm", "pic",  "ktx"};
    return f;
}
const std::vector<std::string>& allowedOtherFormats() {
    // Shader sources (text handed to the GPU driver, never run here) and
    // fonts (osgText), both parsed as data.
    static const std::vector<std::string> f{"glsl", "vert", "frag", "geom", "tctrl", "teval",
                                            "comp", "gl",   "ttf",  "otf",  "ttc",   "txf"};
    return f;
}

std::string sceneFormatRefusal(const std::string& fileName) {
    return refusalFor(fileName, {&allowedSceneFormats()});
}

std::string formatRefusal(const std::string& fileName) {
    return refusalFor(fileName, {&allowedSceneFormats(), &allowedImageFormats(), &allowedOtherFormats()});
}

ReferenceRules rulesForScene(const std::string& scenePath, bool allowExternal) {
    ReferenceRules r;
    r.allowExternal = allowExternal;
    std::string folder = osgDB::getFilePath(scenePath);
    r.roots.push_back(folder.empty() ? "." : folder);
    // A scene opened through a symbolic link: its real folder too.
    std::string real = canonical(scenePath);
    if (!real.empty()) r.roots.push_back(osgDB::getFilePath(real));
    for (const auto& p : osgDB::Registry::instance()->getDataFilePathList())
        if (!p.empty()) r.roots.push_back(p);
    return r;
}

ReferencePolicy::ReferencePolicy(ReferenceRules rules) : m_rules(std::move(rules)) {
    std::vector<std::string> roots;
    for (const auto& r : m_rules.roots) {
        std::string c = canonical(r);
        if (!c.empty() && !listed(roots, c)) roots.push_back(c);
    }
    m_rules.roots = roots;
}

ReferencePolicy::Reading::Reading(ReferencePolicy* policy, const std::string& f) : p(policy) {
    std::lock_guard<std::recursive_mutex> lock(p->m_mutex);
    p->m_stack.push_back(f);
}
ReferencePolicy::Reading::~Reading() {
    std::lock_guard<std::recursive_mutex> lock(p->m_mutex);
    p->m_stack.pop_back();
}

std::string ReferencePolicy::currentFile() const {
    std::lock_guard<std::recursive_mutex> lock(m_mutex);
    return m_stack.empty() ? std::string() : m_stack.back();
}

void ReferencePolicy::record(ExternalReference r) {
    std::lock_guard<std::recursive_mutex> lock(m_mutex);
    for (const auto& have : m_refs)
        if (have.kind == r.kind && have.name == r.name && have.referrer == r.referrer && have.status == r.status)
            return;            // OSG reads a shared image once per use
    if (r.status == "loaded")  // found on a later try (a ProxyNode child read again from its file's real folder)
        m_refs.erase(std::remove_if(m_refs.begin(), m_refs.end(),
                                    [&](const ExternalReference& h) {
                                        return h.kind == r.kind && h.name == r.name && h.referrer == r.referrer &&
                                               h.status == "not found";
                                    }),
                     m_refs.end());
    m_refs.push_back(std::move(r));
}

std::vector<ExternalReference> ReferencePolicy::references() const {
    std::lock_guard<std::recursive_mutex> lock(m_mutex);
    return m_refs;
}

void ReferencePolicy::attachNodePath(const std::string& name, const std::string& nodePath) {
    std::lock_guard<std::recursive_mutex> lock(m_mutex);
    for (auto& r : m_refs)
        if (r.name == name && r.node.empty()) r.node = nodePath;
}

bool ReferencePolicy::admit(const char* kind, const std::string& name, const osgDB::Options* options,
                            std::string& resolved, RR& refusal) {
    std::lock_guard<std::recursive_mutex> lock(m_mutex);
    const std::string k = kind;
    std::vector<const std::vector<std::string>*> allowed;
    if (k == "scene")
        allowed = {&allowedSceneFormats()};
    else if (k == "image" || k == "heightfield")
        allowed = {&allowedImageFormats()};
    else if (k == "shader")
        allowed = {&allowedOtherFormats()};
    else if (k == "object")
        allowed = {&allowedSceneFormats(), &allowedImageFormats(), &allowedOtherFormats()};
    const bool top = !m_sawTop && m_stack.empty() && !m_rules.formatsOnly;
    std::string why = allowed.empty() ? "'" + k + "' files are never read" : refusalFor(name, allowed);
    if (top) {
        // The scene file itself: chosen by the user, so only its format is checked.
        m_sawTop = true;
        if (!why.empty()) {
            refusal = RR(name + ": refused: " + why);
            return false;
        }
        resolved = name;
        return true;
    }
    ExternalReference r{k, name, "", currentFile(), "", "refused", ""};
    auto refuse = [&](const std::string& reason) {
        r.reason = reason;
        refusal = RR("'" + name + "' refused: " + reason);
        if (!m_rules.formatsOnly) record(r);
        return false;
    };
    if (!why.empty()) return refuse(why);
    if (m_rules.formatsOnly) {
        resolved = name;
        return true;
    }
    const bool absolute = !name.empty() && name[0] == '/';
    std::string found = osgDB::findDataFile(name, options);
    if (found.empty()) {
        if (absolute && !m_rules.allowExternal)
            return refuse("an absolute path outside the scene's folder (--allow-external-refs allows it)");
        r.status = "not found";
        r.reason = "no such file in the scene's folder or the search path (OSG_FILE_PATH)";
        record(r);
        refusal = RR(RR::FILE_NOT_FOUND);
        return false;
    }
    std::string real = canonical(found);
    if (real.empty()) return refuse("cannot resolve '" + found + "'");
    r.resolved = real;
    bool confined = m_rules.allowExternal;
    for (const auto& root : m_rules.roots) confined = confined || inside(real, root);
    if (!confined)
        return refuse(std::string(absolute ? "an absolute path" : "resolves to '" + real + "'") +
                      " outside the scene's folder and the search path (OSG_FILE_PATH); --allow-external-refs "
                      "allows it");
    std::string archive = archiveComponent(real);
    if (!archive.empty()) return refuse("lies inside the archive '" + archive + "'; archives are not opened");
    if (listed(m_stack, real)) return refuse("refers back to a file that is being read (a reference cycle)");
    if (m_stack.size() > size_t(kMaxReferenceDepth))
        return refuse("files nest more than " + std::to_string(kMaxReferenceDepth) + " references deep");
    resolved = real;
    return true;
}

template <class Impl>
osgDB::ReaderWriter::ReadResult ReferencePolicy::guardedRead(const char* kind, const std::string& file,
                                                             const osgDB::Options* options, Impl impl) {
    std::string resolved;
    RR refusal;
    bool wasTop;
    {
        std::lock_guard<std::recursive_mutex> lock(m_mutex);
        wasTop = !m_sawTop && m_stack.empty() && !m_rules.formatsOnly;
        if (!admit(kind, file, options, resolved, refusal)) return refusal;
    }
    RR rr;
    {
        std::string c = wasTop ? canonical(resolved) : resolved;
        Reading reading(this, c.empty() ? resolved : c);
        rr = impl(resolved, options);
    }
    if (!wasTop && !m_rules.formatsOnly) {
        std::lock_guard<std::recursive_mutex> lock(m_mutex);
        ExternalReference r{kind, file, resolved, currentFile(), "", "loaded", ""};
        if (!rr.validObject()) {
            r.status = "failed";
            r.reason = rr.message().empty() ? "the reader could not read it" : rr.message();
        }
        record(r);
    }
    return rr;
}

osgDB::ReaderWriter::ReadResult ReferencePolicy::openArchive(const std::string& file,
                                                             osgDB::ReaderWriter::ArchiveStatus, unsigned int,
                                                             const osgDB::Options*) {
    if (!m_rules.formatsOnly) record({"archive", file, "", currentFile(), "", "refused", "archives are not opened"});
    return RR("'" + file + "' refused: archives are not opened");
}
osgDB::ReaderWriter::ReadResult ReferencePolicy::readScript(const std::string& file, const osgDB::Options*) {
    if (!m_rules.formatsOnly)
        record({"script", file, "", currentFile(), "", "refused", "scripts are never read or run"});
    return RR("'" + file + "' refused: scripts are never read or run");
}
osgDB::ReaderWriter::ReadResult ReferencePolicy::readObject(const std::string& file, const osgDB::Options* o) {
    return guardedRead("object", file, o, [](const std::string& f, const osgDB::Options* opt) {
        return osgDB::Registry::instance()->readObjectImplementation(f, opt);
    });
}
osgDB::ReaderWriter::ReadResult ReferencePolicy::readImage(const std::string& file, const osgDB::Options* o) {
    return guardedRead("image", file, o, [](const std::string& f, const osgDB::Options* opt) {
        return osgDB::Registry::instance()->readImageImplementation(f, opt);
    });
}
osgDB::ReaderWriter::ReadResult ReferencePolicy::readHeightField(const std::string& file, const osgDB::Options* o) {
    return guardedRead("heightfield", file, o, [](const std::string& f, const osgDB::Options* opt) {
        return osgDB::Registry::instance()->readHeightFieldImplementation(f, opt);
    });
}
osgDB::ReaderWriter::ReadResult ReferencePolicy::readNode(const std::string& file, const osgDB::Options* o) {
    return guardedRead("scene", file, o, [](const std::string& f, const osgDB::Options* opt) {
        return osgDB::Registry::instance()->readNodeImplementation(f, opt);
    });
}
osgDB::ReaderWriter::ReadResult ReferencePolicy::readShader(const std::string& file, const osgDB::Options* o) {
    return guardedRead("shader", file, o, [](const std::string& f, const osgDB::Options* opt) {
        return osgDB::Registry::instance()->readShaderImplementation(f, opt);
    });
}

void installRegistryPolicy() {
    static std::once_flag once;
    std::call_once(once, [] {
        ReferenceRules r;
        r.formatsOnly = true;
        osgDB::Registry::instance()->setReadFileCallback(new ReferencePolicy(r));
    });
}

// ---- making the graph self-contained ---------------------------------------

namespace {

/// Collects the ProxyNodes and PagedLODs of a subgraph (not descending into
/// them: their children may come from other files) with their node paths.
class ExternalNodeCollector : public osg::NodeVisitor {
public:
    ExternalNodeCollector() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
    void apply(osg::ProxyNode& n) override { found(n); }
    void apply(osg::PagedLOD& n) override { found(n); }
    void apply(osg::Node& n) override {
        if (m_seen.insert(&n).second) traverse(n);
    }
    std::vector<std::pair<osg::Group*, osg::NodePath>> nodes;

private:
    void found(osg::Group& n) {
        if (m_seen.insert(&n).second) nodes.push_back({&n, getNodePath()});
    }
    std::unordered_set<osg::Node*> m_seen;
};

struct Resolver {
    ReferencePolicy& policy;
    const osgDB::Options* options;
    std::string sceneFile;

    std::string resolvedOf(const std::string& name) const {
        for (const auto& r : policy.references())
            if (r.name == name && r.status == "loaded") return r.resolved;
        return {};
    }

    osg::ref_ptr<osg::Node> load(const std::string& name, const std::string& container, const std::string& where) {
        osg::ref_ptr<osgDB::Options> o =
            options ? static_cast<osgDB::Options*>(options->clone(osg::CopyOp::SHALLOW_COPY)) : new osgDB::Options;
        o->getDatabasePathList().push_front(osgDB::getFilePath(container));
        osgDB::ReaderWriter::ReadResult rr = osgDB::Registry::instance()->readNode(name, o.get());
        policy.attachNodePath(name, where);
        osg::ref_ptr<osg::Node> n = rr.getNode();
        if (n) checkGraphStructure(n.get(), name);
        return n;
    }

    /// Resolves the subgraph `root` read from `container` (a file), whose
    /// node path from the scene's root is `prefix`. Returns the replacement
    /// of `root` itself, or null when it stays.
    osg::ref_ptr<osg::Node> resolve(osg::Node* root, const std::string& container, const osg::NodePath& prefix) {
        ReferencePolicy::Reading reading(&policy, container);
        ExternalNodeCollector c;
        root->accept(c);
        osg::ref_ptr<osg::Node> newRoot;
        for (auto& [node, relPath] : c.nodes) {
            osg::ref_ptr<osg::Group> hold = node;  // replacing it in its parents may drop the last reference
            osg::NodePath path = prefix;
            if (!path.empty() && !relPath.empty() && relPath.front() == path.back()) path.pop_back();
            path.insert(path.end(), relPath.begin(), relPath.end());
            const std::string where = nodePathString(path);
            osg::ref_ptr<osg::Group> replacement;
            std::vector<std::string> childFiles;  // the file each child came from (empty: inline)
            if (auto* proxy = dynamic_cast<osg::ProxyNode*>(node)) {
                osg::ref_ptr<osg::Group> g = new osg::Group(*proxy, osg::CopyOp::SHALLOW_COPY);
                childFiles.assign(g->getNumChildren(), std::string());
                const bool automatic = proxy->getLoadingExternalReferenceMode() != osg::ProxyNode::NO_AUTOMATIC_LOADING;
                for (unsigned i = 0; i < proxy->getNumFileNames(); ++i) {
                    const std::string& f = proxy->getFileName(i);
                    if (f.empty()) continue;
                    policy.attachNodePath(f, where);
                    if (i < proxy->getNumChildren()) {
                        if (i < childFiles.size()) childFiles[i] = resolvedOf(f);
                        continue;
                    }
                    if (!automatic) continue;
                    std::string name = proxy->getDatabasePath() + f;
                    osg::ref_ptr<osg::Node> child = load(name, container, where);
                    if (!child) continue;
                    g->insertChild(std::min(i, g->getNumChildren()), child.get());
                    childFiles.insert(childFiles.begin() + std::min<size_t>(i, childFiles.size()), resolvedOf(name));
                }
                replacement = g;
            } else if (auto* plod = dynamic_cast<osg::PagedLOD*>(node)) {
                osg::ref_ptr<osg::LOD> lod = new osg::LOD(*plod, osg::CopyOp::SHALLOW_COPY);
                childFiles.assign(lod->getNumChildren(), std::string());
                for (unsigned i = 0; i < plod->getNumFileNames(); ++i) {
                    const std::string& f = plod->getFileName(i);
                    if (f.empty() || i < lod->getNumChildren()) continue;
                    std::string name = plod->getDatabasePath() + f;
                    osg::ref_ptr<osg::Node> child = load(name, container, where);
                    // A level that could not be read stays an empty group, so the
                    // later levels keep their ranges.
                    if (!child) child = new osg::Group;
                    while (lod->getNumChildren() < i) {
                        lod->addChild(new osg::Group);
                        childFiles.push_back({});
                    }
                    lod->insertChild(i, child.get());
                    childFiles.insert(childFiles.begin() + std::min<size_t>(i, childFiles.size()), resolvedOf(name));
                }
                replacement = lod;
            }
            if (!replacement) continue;
            // The children, in turn, from their own files.
            osg::NodePath childPrefix = path;
            childPrefix.back() = replacement.get();
            for (unsigned i = 0; i < replacement->getNumChildren(); ++i) {
                osg::Node* child = replacement->getChild(i);
                std::string from = i < childFiles.size() && !childFiles[i].empty() ? childFiles[i] : container;
                osg::NodePath p = childPrefix;
                p.push_back(child);
                if (osg::ref_ptr<osg::Node> r = resolve(child, from, p)) replacement->setChild(i, r.get());
            }
            osg::Node::ParentList parents = node->getParents();
            for (osg::Group* parent : parents) parent->replaceChild(node, replacement.get());
            if (node == root) newRoot = replacement;
        }
        return newRoot;
    }
};

/// Removes script callbacks (osg::ScriptNodeCallback in any node's update,
/// event or cull chain) and lists them.
class ScriptStripper : public osg::NodeVisitor {
public:
    explicit ScriptStripper(std::vector<ScriptCallback>& out) : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN), m_out(out) {}
    void apply(osg::Node& n) override {
        if (!m_seen.insert(&n).second) return;
        strip(n, "update", n.getUpdateCallback(), [&](osg::Callback* c) { n.removeUpdateCallback(c); });
        strip(n, "event", n.getEventCallback(), [&](osg::Callback* c) { n.removeEventCallback(c); });
        strip(n, "cull", n.getCullCallback(), [&](osg::Callback* c) { n.removeCullCallback(c); });
        traverse(n);
    }

private:
    template <class Remove>
    void strip(osg::Node& n, const char* slot, osg::Callback* first, Remove remove) {
        std::vector<osg::ref_ptr<osg::Callback>> scripts;
        for (osg::Callback* c = first; c; c = c->getNestedCallback())
            if (dynamic_cast<osg::ScriptNodeCallback*>(c)) scripts.push_back(c);
        for (auto& c : scripts) {
            auto* s = dynamic_cast<osg::ScriptNodeCallback*>(c.get());
            std::string what = s->getScript() ? s->getScript()->getLanguage() : std::string();
            if (s->getScript() && !s->getScript()->getName().empty()) what += " '" + s->getScript()->getName() + "'";
            if (!s->getEntryPoint().empty()) what += " entry " + s->getEntryPoint();
            osg::NodePath p = getNodePath();
            m_out.push_back({nodePathString(p), slot, what.empty() ? "unnamed script" : what});
            remove(c.get());
        }
    }
    std::vector<ScriptCallback>& m_out;
    std::unordered_set<osg::Node*> m_seen;
};

}  // namespace

osg::ref_ptr<osg::Node> resolveExternalChildren(osg::Node* root, ReferencePolicy& policy, const osgDB::Options* options,
                                                const std::string& sceneFile, std::vector<ScriptCallback>& scripts) {
    osg::ref_ptr<osg::Node> keep = root;
    Resolver r{policy, options, sceneFile};
    std::string top = canonical(sceneFile);
    osg::ref_ptr<osg::Node> replaced = r.resolve(root, top.empty() ? sceneFile : top, osg::NodePath{root});
    osg::ref_ptr<osg::Node> result = replaced ? replaced : keep;
    stripScriptCallbacks(result.get(), scripts);
    return result;
}

void stripScriptCallbacks(osg::Node* root, std::vector<ScriptCallback>& scripts) {
    if (!root) return;
    ScriptStripper s(scripts);
    root->accept(s);
}

std::vector<std::string> referenceProblems(const std::string& sceneFile, const std::vector<ExternalReference>& refs) {
    std::vector<std::string> out;
    for (const auto& r : refs) {
        if (r.status == "loaded") continue;
        // Images not found or unreadable are reported by the loader's image guard.
        if (r.kind == "image" && r.status != "refused") continue;
        std::string where = !r.node.empty()                                  ? r.node
                            : !r.referrer.empty() && r.referrer != sceneFile ? "in '" + r.referrer + "'"
                                                                             : std::string("the scene");
        std::string what = r.kind == "image" ? "texture image" : r.kind == "scene" ? "reference" : r.kind;
        std::string line = sceneFile + ": " + where + ": " + what + " '" + r.name + "' ";
        if (r.status == "refused")
            line += "refused: " + r.reason;
        else if (r.status == "not found")
            line += "not found (" + r.reason + ")";
        else
            line += "could not be read: " + r.reason;
        out.push_back(line + "; the rest of the scene loads");
    }
    return out;
}

namespace {
constexpr char kSep = '\x1f';
std::vector<std::string> splitFields(const std::string& s) {
    std::vector<std::string> f;
    size_t at = 0;
    for (;;) {
        size_t end = s.find(kSep, at);
        f.push_back(s.substr(at, end == std::string::npos ? std::string::npos : end - at));
        if (end == std::string::npos) return f;
        at = end + 1;
    }
}
}  // namespace

std::string encodeReference(const ExternalReference& r) {
    return r.kind + kSep + r.name + kSep + r.resolved + kSep + r.referrer + kSep + r.node + kSep + r.status + kSep +
           r.reason;
}
bool decodeReference(const std::string& s, ExternalReference& r) {
    auto f = splitFields(s);
    if (f.size() != 7) return false;
    r = {f[0], f[1], f[2], f[3], f[4], f[5], f[6]};
    return true;
}
std::string encodeScript(const ScriptCallback& s) {
    return s.node + kSep + s.slot + kSep + s.script;
}
bool decodeScript(const std::string& s, ScriptCallback& out) {
    auto f = splitFields(s);
    if (f.size() != 3) return false;
    out = {f[0], f[1], f[2]};
    return true;
}

}  // namespace specula

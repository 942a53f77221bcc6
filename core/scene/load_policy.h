#pragma once
/// What osgDB may read while Specula opens a scene, and where from.
///
/// OSG chooses a plugin by the file name's extension, and some plugins do
/// far more than parse data: the `lua` plugin runs the file with Lua's full
/// standard library (os.execute), `tgz`/`osgtgz` unpack by running a shell
/// command built from the file name, `curl` fetches any http/https/ftp
/// address, and pseudo-loaders (`trans`, `rot`, `scale`, ...) read another
/// file by a name taken from this one. A scene names such files through
/// ProxyNode, PagedLOD, texture images and the like. So every read osgDB
/// makes during a load goes through ReferencePolicy (an osgDB read-file
/// callback, set both on the load's Options and on the registry):
///   - only the data-only formats below are read; everything else is
///     refused before any plugin is looked up;
///   - a reference must resolve inside the scene's folder or a folder of
///     the search path (OSG_FILE_PATH); absolute paths and `..` climbing out
///     are refused unless external references are allowed.
/// Each reference is recorded (loaded, refused, not found) for `info` and
/// for the load's warnings.
#include <mutex>
#include <osg/Node>
#include <osg/ref_ptr>
#include <osgDB/Callbacks>
#include <string>
#include <vector>

namespace specula {

/// One file a scene referred to.
struct ExternalReference {
    std::string kind;      // "scene", "image", "object", "shader", "heightfield", "archive", "script"
    std::string name;      // as the scene names it
    std::string resolved;  // the file it resolved to (empty when refused before resolving, or not found)
    std::string referrer;  // the file that names it
    std::string node;      // the node path that names it, when known (ProxyNode, PagedLOD)
    std::string status;    // "loaded", "refused", "not found", "failed"
    std::string reason;    // why refused or failed (empty when loaded)
};

/// A script callback (osg::ScriptNodeCallback) found in a scene: removed from
/// the graph before anything could run it.
struct ScriptCallback {
    std::string node;    // node path
    std::string slot;    // "update", "event", "cull"
    std::string script;  // the script's name or language, as far as the file says
};

/// What a load read besides the scene file itself.
struct LoadReport {
    std::vector<ExternalReference> references;
    std::vector<ScriptCallback> scripts;
};

/// The formats osgDB may read (lower-case extensions). Scene formats: the
/// OSG native ones and the interchange formats whose plugins only parse;
/// image, shader-source and font formats likewise.
const std::vector<std::string>& allowedSceneFormats();
const std::vector<std::string>& allowedImageFormats();
const std::vector<std::string>& allowedOtherFormats();

/// Empty when osgDB may read a file with this name; otherwise why not
/// (the name's extension or form, nothing on disk is looked at).
std::string formatRefusal(const std::string& fileName);
/// The same for a scene file opened by the user (scene formats only).
std::string sceneFormatRefusal(const std::string& fileName);

struct ReferenceRules {
    /// Folders references may resolve into (made canonical by the policy).
    std::vector<std::string> roots;
    /// Absolute paths and folders outside `roots` allowed too (the format
    /// allowlist still applies).
    bool allowExternal = false;
    /// Only the format allowlist, no folder confinement (for reads that are
    /// not part of a scene load, through the registry's callback).
    bool formatsOnly = false;
};

/// The roots for a scene file: its folder and the registry's data file path
/// (OSG_FILE_PATH).
ReferenceRules rulesForScene(const std::string& scenePath, bool allowExternal);

class ReferencePolicy : public osgDB::ReadFileCallback {
public:
    using RR = osgDB::ReaderWriter::ReadResult;
    explicit ReferencePolicy(ReferenceRules rules);

    /// Checks one read. Returns true with the file to read in `resolved`;
    /// false with the result to return (refused or not found), recorded.
    /// The first read of a load (the scene file itself) is checked for its
    /// format only and is not recorded.
    bool admit(const char* kind, const std::string& name, const osgDB::Options* options, std::string& resolved,
               RR& refusal);

    RR openArchive(const std::string& file, osgDB::ReaderWriter::ArchiveStatus, unsigned int,
                   const osgDB::Options*) override;
    RR readObject(const std::string& file, const osgDB::Options* options) override;
    RR readImage(const std::string& file, const osgDB::Options* options) override;
    RR readHeightField(const std::string& file, const osgDB::Options* options) override;
    RR readNode(const std::string& file, const osgDB::Options* options) override;
    RR readShader(const std::string& file, const osgDB::Options* options) override;
    RR readScript(const std::string& file, const osgDB::Options* options) override;

    std::vector<ExternalReference> references() const;
    /// Sets the node path of the references named `name` that have none yet.
    void attachNodePath(const std::string& name, const std::string& nodePath);
    void record(ExternalReference r);

    /// The file being read at the top of the stack (the referrer of what it names).
    std::string currentFile() const;
    /// Marks `f` as being read for as long as it lives (referrer, cycles).
    struct Reading {
        ReferencePolicy* p;
        Reading(ReferencePolicy* policy, const std::string& f);
        ~Reading();
    };

private:
    template <class Impl>
    RR guardedRead(const char* kind, const std::string& file, const osgDB::Options* options, Impl impl);
    ReferenceRules m_rules;
    mutable std::recursive_mutex m_mutex;
    std::vector<std::string> m_stack;  // files being read, outermost first
    bool m_sawTop = false;
    std::vector<ExternalReference> m_refs;
};

/// Puts a format-only ReferencePolicy on osgDB's registry (once), so that
/// any osgDB read in this process outside a scene load (a plugin that reads
/// without passing its options on, the workbench's viewer) obeys the format
/// allowlist too. Idempotent.
void installRegistryPolicy();

/// Makes a loaded graph self-contained and inert before it leaves the
/// reader: each ProxyNode becomes a Group and each PagedLOD an LOD, with the
/// children they name read now through `policy` (the .osgb stream the
/// worker sends back keeps no child named by file, and nothing downstream
/// reads files); script callbacks are removed and listed in `scripts`.
/// Nested files are resolved to at most kMaxReferenceDepth levels.
/// Returns the new root (the old one if it was neither).
constexpr int kMaxReferenceDepth = 16;
osg::ref_ptr<osg::Node> resolveExternalChildren(osg::Node* root, ReferencePolicy& policy, const osgDB::Options* options,
                                                const std::string& sceneFile, std::vector<ScriptCallback>& scripts);

/// Removes the script callbacks of a graph and appends them to `scripts`.
void stripScriptCallbacks(osg::Node* root, std::vector<ScriptCallback>& scripts);

/// One line per reference that did not load, naming the node path (or the
/// file that names it), the file name and the reason.
std::vector<std::string> referenceProblems(const std::string& sceneFile, const std::vector<ExternalReference>& refs);

/// Transport between the loader's worker and the program (one line of
/// unit-separated fields each).
std::string encodeReference(const ExternalReference& r);
bool decodeReference(const std::string& s, ExternalReference& r);
std::string encodeScript(const ScriptCallback& s);
bool decodeScript(const std::string& s, ScriptCallback& out);

}  // namespace specula

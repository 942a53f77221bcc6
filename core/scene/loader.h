#pragma once
/// Reading scene files through osgDB without letting a bad file take the
/// program down.
///
/// OSG's readers crash, hang and abort on corrupted input (3ds, osgb, osgt,
/// ive and dae all did when fed corrupted files), and a try/catch cannot stop a segfault inside a
/// plugin. So by default the file is read in a child process with a
/// memory limit and a wall-clock timeout. The child is this program
/// re-executed in loader mode (fork, then exec at once, so none of this
/// process's threads, locks or allocator state is copied into it; see
/// loader_server.cpp). It reads the file with osgDB,
/// checks the texture images against the budget, and sends the graph back as
/// .osgb with the image data embedded; the parent reads that well-formed
/// stream. A crash, hang, abort or out-of-memory in the child becomes a
/// specula::Error naming the file and what happened. The loader's files, one
/// a role, are listed in core/scene/loader_parts.h.
///
/// Environment overrides (read by defaultLoadOptions): SPECULA_LOAD_IN_PROCESS=1
/// (no child: for debuggers), SPECULA_LOAD_TIMEOUT (seconds),
/// SPECULA_LOAD_MEMORY_MB (the child's memory budget).
#include <cstddef>
#include <mutex>
#include <osg/Node>
#include <osg/ref_ptr>
#include <string>
#include <vector>

#include "core/scene/graph_checks.h"
#include "core/scene/load_policy.h"

namespace specula {

struct LoadOptions {
    /// Read in a child process (the default). False reads in this process:
    /// faster by a process start and a re-serialisation, but a crashing plugin crashes us.
    bool isolate = true;
    double timeoutSeconds = 120;
    /// Address space the child may add to what it inherits (RLIMIT_AS). 0: the
    /// default, min(8 GiB, half the physical memory). Not applied in builds
    /// with AddressSanitizer or ThreadSanitizer, whose shadow memory it would starve.
    size_t memoryBudgetBytes = 0;
    /// Texture images with more texels than this are refused, before OSG
    /// decodes them where their header can be read (the same budget as
    /// ExtractOptions::maxTextureTexels).
    size_t maxImageTexels = size_t(16384) * 16384;
    /// References (ProxyNode, PagedLOD, images) may resolve outside the
    /// scene's folder and the search path (--allow-external-refs); the
    /// format allowlist applies either way (core/scene/load_policy.h).
    bool allowExternalRefs = false;
};

/// The process-wide default of LoadOptions::allowExternalRefs that
/// defaultLoadOptions() uses: the command line's --allow-external-refs, the
/// workbench's open dialog.
void setAllowExternalRefsDefault(bool allow);
bool allowExternalRefsDefault();

/// The program the loader process is started from: empty (the default) is
/// this program (/proc/self/exe). A host that is not a Specula program (the
/// Python module inside python3) names the `specula` executable, which
/// carries the loader process's entry.
void setLoaderExecutable(const std::string& path);

/// The defaults with the environment overrides applied.
LoadOptions defaultLoadOptions();

/// Reads a scene file. Throws specula::Error on failure; never returns null.
/// Texture images that could not be read are reported in `warnings` (the
/// scene still loads, as OSG's viewer would show it, untextured there).
/// Held by every load around its osgDB use, so loads run one at a time and
/// never beside another thread's osgDB use. Code that uses osgDB on a thread
/// that may run while another thread loads (a scene save, say) holds it too.
std::recursive_mutex& osgDbMutex();

osg::ref_ptr<osg::Node> loadSceneFile(const std::string& path);
/// `report`, when given, receives every file the scene referred to (loaded
/// or refused) and the script callbacks removed from it.
osg::ref_ptr<osg::Node> loadSceneFile(const std::string& path, const LoadOptions& options,
                                      std::vector<std::string>* warnings = nullptr, LoadReport* report = nullptr);

/// Reads a scene held in memory with the osgDB reader for `extension`
/// ("osgt", "obj", ...), in this process and unguarded: for the fuzzer and
/// for tests. `name` is used in messages. Throws specula::Error.
osg::ref_ptr<osg::Node> readSceneFromMemory(const std::string& bytes, const std::string& extension,
                                            const std::string& name);

}  // namespace specula

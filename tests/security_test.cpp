// Opening a scene runs no code and reaches no network: each attack is a
// fixture made here, in a temporary folder (marker files, a loopback HTTP
// listener counting connections). Where OSG's plugin for an attack is
// installed, a control run of OSG's own osgconv on the same fixture shows
// the attack is live (the marker appears, the connection arrives), so the
// refusal is what stops it; where the plugin is absent, the refusal message
// (produced before any plugin lookup) is what the test checks.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <osg/Image>
#include <osg/PagedLOD>
#include <osg/ProxyNode>
#include <osg/ScriptEngine>
#include <osg/Texture2D>
#include <osgDB/Registry>
#include <osgDB/WriteFile>
#include <thread>

#include "core/base/error.h"
#include "core/scene/extract.h"
#include "core/scene/load_policy.h"
#include "core/scene/loader.h"
#include "core/scene/sandbox.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

const std::string kPlugins = "/usr/lib/x86_64-linux-gnu/osgPlugins-3.6.5/";
bool havePlugin(const std::string& name) {
    return fs::exists(kPlugins + "osgdb_" + name + ".so");
}

/// A quad (two triangles) the tracer can see, so a scene whose references
/// are refused still loads and renders.
osg::ref_ptr<osg::Node> quad(float z = 0) {
    return test::geodeOf(test::makeQuad(-1, -1, 1, 1, z).get(), "quad");
}

void write(const osg::Node& n, const std::string& path) {
    ASSERT_TRUE(osgDB::writeNodeFile(n, path)) << path;
}

/// root { quad, ProxyNode naming `ref` }.
void writeProxyScene(const std::string& path, const std::string& ref) {
    ASSERT_TRUE(test::writeProxyScene(path, ref)) << path;
}

/// root { quad, PagedLOD whose only level (range 0..1e30) is `ref` }.
void writePagedScene(const std::string& path, const std::string& ref) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("root");
    root->addChild(quad());
    osg::ref_ptr<osg::PagedLOD> plod = new osg::PagedLOD;
    plod->setName("paged");
    plod->setFileName(0, ref);
    plod->setRange(0, 0, 1e30f);
    plod->setCenterMode(osg::LOD::USE_BOUNDING_SPHERE_CENTER);
    root->addChild(plod);
    write(*root, path);
}

struct Loaded {
    osg::ref_ptr<osg::Node> root;
    std::vector<std::string> warnings;
    LoadReport report;
    std::string error;
    size_t triangles = 0;
};

Loaded load(const std::string& path, bool isolate, bool allowExternal = false) {
    Loaded l;
    LoadOptions o = defaultLoadOptions();
    o.isolate = isolate;
    o.allowExternalRefs = allowExternal;
    try {
        l.root = loadSceneFile(path, o, &l.warnings, &l.report);
        std::vector<std::string> w;
        l.triangles = extractScene(l.root.get(), path, ExtractOptions{}, w).triangleCount();
    } catch (const Error& e) {
        l.error = e.what();
    }
    return l;
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += x + "\n";
    return s;
}

/// The one warning line that names `ref`, or empty.
std::string warningNaming(const Loaded& l, const std::string& ref) {
    for (const auto& w : l.warnings)
        if (w.find("'" + ref + "'") != std::string::npos) return w;
    return {};
}

/// Runs a shell command in `dir`; returns its exit code, output in `out`.
int runIn(const std::string& dir, const std::string& cmd, std::string* out = nullptr,
          const std::string& env = "OSG_NOTIFY_LEVEL=FATAL") {
    std::string full = "cd " + test::shellQuote(dir) + " && env " + env + " " + cmd + " 2>&1";
    FILE* p = popen(full.c_str(), "r");
    if (!p) return -1;
    std::string s;
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) s.append(buf, n);
    int status = pclose(p);
    if (out) *out = s;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
std::string speculaBin() {
    return test::shellQuote(SPECULA_BINARY);
}

using Listener = test::LoopbackListener;

}  // namespace

// ---- the attacks -------------------------------------------------------------

TEST(SecurityAttacks, ProxyNodeNamingALuaScriptRunsNothing) {
    test::TempDir dir;
    const std::string marker = dir.file("lua-ran");
    test::writeFileBytes(dir.file("payload.lua"), "os.execute(\"touch '" + marker + "'\")\n");
    writeProxyScene(dir.file("scene.osgt"), "payload.lua");
    for (bool isolate : {true, false}) {
        Loaded l = load(dir.file("scene.osgt"), isolate);
        ASSERT_TRUE(l.error.empty()) << l.error;
        EXPECT_EQ(l.triangles, 2u) << "the rest of the scene loads";
        std::string w = warningNaming(l, "payload.lua");
        EXPECT_NE(w.find("refused"), std::string::npos) << joined(l.warnings);
        EXPECT_NE(w.find("root/proxy"), std::string::npos) << "names the node path: " << w;
        EXPECT_NE(w.find("script"), std::string::npos) << w;
        EXPECT_FALSE(test::fileExists(marker)) << (isolate ? "worker" : "in process");
    }
    std::string out;
    EXPECT_EQ(runIn(dir.path(), speculaBin() + " render scene.osgt --width 16 --height 16 --out out.png", &out), 0)
        << out;
    EXPECT_NE(out.find("'payload.lua' refused"), std::string::npos) << out;
    EXPECT_FALSE(test::fileExists(marker));
    if (!havePlugin("lua")) {
        std::cout << "note: OSG's lua plugin is not installed; the refusal above is checked, not a live attack\n";
        return;
    }
    // Control: OSG's own converter runs the payload.
    runIn(dir.path(), "osgconv scene.osgt control.osgt");
    EXPECT_TRUE(test::fileExists(marker)) << "the fixture is a live attack through OSG's lua plugin";
}

TEST(SecurityAttacks, OpeningALuaFileDirectlyIsRefusedBeforeAnyPlugin) {
    test::TempDir dir;
    const std::string marker = dir.file("lua-ran");
    test::writeFileBytes(dir.file("payload.lua"), "os.execute(\"touch '" + marker + "'\")\n");
    for (bool isolate : {true, false}) {
        Loaded l = load(dir.file("payload.lua"), isolate);
        EXPECT_NE(l.error.find("payload.lua: refused: '.lua' is a script format"), std::string::npos) << l.error;
        EXPECT_FALSE(test::fileExists(marker));
    }
    std::string out;
    EXPECT_EQ(runIn(dir.path(), speculaBin() + " info payload.lua", &out), 1) << out;
    EXPECT_NE(out.find("payload.lua: refused"), std::string::npos) << out;
    EXPECT_FALSE(test::fileExists(marker));
    // The refusal comes before the plugin lookup: the CLI process never loads osgdb_lua.
    EXPECT_EQ(runIn(dir.path(), speculaBin() + " info payload.lua", &out, "OSG_NOTIFY_LEVEL=DEBUG_INFO"), 1);
    EXPECT_EQ(out.find("osgdb_lua"), std::string::npos) << out;
    EXPECT_THROW(readSceneFromMemory("os.exit(1)", "lua", "memory.lua"), Error);
}

TEST(SecurityAttacks, ShellInjectionThroughATgzFileNameRunsNothing) {
    test::TempDir dir;
    const std::string name = "a;touch pwned;b.tgz";
    test::writeFileBytes(dir.file(name), "not really an archive\n");
    writeProxyScene(dir.file("scene.osgt"), name);
    std::string out;
    EXPECT_EQ(runIn(dir.path(), speculaBin() + " render scene.osgt --width 16 --height 16 --out out.png", &out), 0)
        << out;
    EXPECT_NE(out.find("'" + name + "' refused"), std::string::npos) << out;
    EXPECT_NE(out.find("archive"), std::string::npos) << out;
    EXPECT_EQ(
        runIn(dir.path(), speculaBin() + " info scene.osgt", &out, "OSG_NOTIFY_LEVEL=FATAL SPECULA_LOAD_IN_PROCESS=1"),
        0)
        << out;
    EXPECT_NE(out.find("'" + name + "' refused"), std::string::npos) << out;
    EXPECT_FALSE(test::fileExists(dir.file("pwned")));
    if (!havePlugin("tgz")) {
        std::cout << "note: OSG's tgz plugin is not installed; the refusal above is checked, not a live attack\n";
        return;
    }
    runIn(dir.path(), "osgconv scene.osgt control.osgt");
    EXPECT_TRUE(test::fileExists(dir.file("pwned"))) << "the fixture is a live attack through OSG's tgz plugin";
}

TEST(SecurityAttacks, HttpReferenceSendsNoRequest) {
    Listener listener;
    ASSERT_GT(listener.port(), 0);
    test::TempDir dir;
    const std::string url = "http://127.0.0.1:" + std::to_string(listener.port()) + "/secret-request.osgt";
    writeProxyScene(dir.file("scene.osgt"), url);
    for (bool isolate : {true, false}) {
        Loaded l = load(dir.file("scene.osgt"), isolate);
        ASSERT_TRUE(l.error.empty()) << l.error;
        EXPECT_EQ(l.triangles, 2u);
        std::string w = warningNaming(l, url);
        EXPECT_NE(w.find("network address"), std::string::npos) << joined(l.warnings);
    }
    std::string out;
    EXPECT_EQ(runIn(dir.path(), speculaBin() + " info scene.osgt", &out), 0) << out;
    EXPECT_NE(out.find(url), std::string::npos) << out;
    EXPECT_EQ(listener.connections(), 0) << "no connection arrives";
    if (!havePlugin("curl")) {
        std::cout << "note: OSG's curl plugin is not installed; the refusal above is checked, not a live attack\n";
        return;
    }
    runIn(dir.path(), "osgconv scene.osgt control.osgt");
    EXPECT_GT(listener.connections(), 0) << "the fixture is a live beacon through OSG's curl plugin";
}

TEST(SecurityAttacks, FormatAllowlist) {
    for (const char* ok : {"a.osgt", "a.osgb", "a.osg", "a.ive", "a.obj", "a.3ds", "a.ply", "a.stl", "a.dae", "a.flt",
                           "a.lwo",  "a.ac",   "a.x",   "a.dxf", "a.iv",  "t.png", "t.JPG", "t.tga", "t.dds", "t.hdr"})
        EXPECT_EQ(formatRefusal(ok), "") << ok;
    for (const char* bad : {"p.lua", "p.js", "p.py", "a.tgz", "a.osgtgz", "a.zip", "a.osga", "a.gz", "a.osgt.trans",
                            "x.osgt.10,0,0.rot", "a.curl", "noextension", "a.pdf", "a.svg", "a.gdal"})
        EXPECT_NE(formatRefusal(bad), "") << bad;
    EXPECT_NE(formatRefusal("https://example.org/a.osgt"), "");
    EXPECT_NE(formatRefusal("ftp://example.org/a.png"), "");
    EXPECT_NE(formatRefusal("pack.osga/inner.osgt"), "") << "a file inside an archive";
    EXPECT_NE(sceneFormatRefusal("t.png"), "") << "an image is not a scene";
}

// ---- defence in depth: the worker's sandbox ---------------------------------

TEST(SecuritySandbox, WorkerCannotExecOrOpenSockets) {
    test::TempDir dir;
    write(*quad(), dir.file("scene.osgt"));
    const std::string marker = dir.file("exec-ran");
    std::string out;
    int code = runIn(dir.path(), speculaBin() + " info scene.osgt", &out,
                     "OSG_NOTIFY_LEVEL=FATAL SPECULA_TEST_SANDBOX_PROBE=" + test::shellQuote(marker));
    EXPECT_EQ(code, 1) << "the load fails cleanly: " << out;
    EXPECT_NE(out.find("scene.osgt: sandbox probe: execve refused (Operation not permitted)"), std::string::npos)
        << out;
    EXPECT_NE(out.find("socket refused (Operation not permitted)"), std::string::npos) << out;
    EXPECT_FALSE(test::fileExists(marker)) << "the shell never ran";
    if (landlockAbiVersion() > 0) {
        EXPECT_NE(out.find("file creation refused"), std::string::npos) << out;
        EXPECT_FALSE(test::fileExists(marker + ".direct"));
    } else {
        std::cout << "note: this kernel has no Landlock; the worker runs with no_new_privs and seccomp only\n";
    }
    // Without the probe the same scene loads: the sandbox leaves reading alone.
    EXPECT_EQ(runIn(dir.path(), speculaBin() + " info scene.osgt", &out), 0) << out;
}

// ---- the legitimate uses ----------------------------------------------------

TEST(SecurityReferences, ProxyNodeAndPagedLodNamingLocalFilesLoadAndRender) {
    test::TempDir dir;
    fs::create_directories(dir.file("parts"));
    write(*quad(0.5f), dir.file("parts/child.osgt"));
    write(*quad(0.5f), dir.file("parts/child.ive"));
    RenderSettings s;
    s.width = 24;
    s.height = 24;
    s.threads = 2;
    s.camera.eye = Vec3d{0, 0, 5};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    for (const char* child : {"parts/child.osgt", "parts/child.ive"}) {
        for (bool paged : {false, true}) {
            const std::string scene = dir.file(std::string(paged ? "paged-" : "proxy-") + (child + 12) + ".osgt");
            paged ? writePagedScene(scene, child) : writeProxyScene(scene, child);
            for (bool isolate : {true, false}) {
                Loaded l = load(scene, isolate);
                ASSERT_TRUE(l.error.empty()) << scene << ": " << l.error;
                EXPECT_EQ(l.triangles, 4u) << scene << (isolate ? " (worker)" : " (in process)") << "\n"
                                           << joined(l.warnings);
                ASSERT_FALSE(l.report.references.empty()) << scene;
                const ExternalReference& r = l.report.references.front();
                EXPECT_EQ(r.status, "loaded") << scene;
                EXPECT_EQ(r.resolved, fs::canonical(dir.file(child)).string());
                EXPECT_EQ(r.node, paged ? "root/paged" : "root/proxy");
            }
            // Renders: the child's quad in front of the scene's shows in the image.
            std::string out;
            EXPECT_EQ(runIn(dir.path(),
                            speculaBin() + " render " + test::shellQuote(scene) +
                                " --width 24 --height 24 --eye 0,0,5 --center 0,0,0 --up 0,1,0 --out r.png",
                            &out),
                      0)
                << out;
            EXPECT_EQ(out.find("warning"), std::string::npos) << out;
        }
    }
}

TEST(SecurityReferences, TexturesResolveThroughOsgFilePath) {
    test::TempDir dir, images;
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(4, 4, 1, GL_RGB, GL_UNSIGNED_BYTE);
    std::fill(img->data(), img->data() + img->getTotalSizeInBytes(), 200);
    ASSERT_TRUE(osgDB::writeImageFile(*img, images.file("tex.png")));
    osg::ref_ptr<osg::Image> byName = new osg::Image;
    byName->setFileName("tex.png");
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(byName.get());
    osg::ref_ptr<osg::Node> q = quad();
    q->getOrCreateStateSet()->setTextureAttributeAndModes(0, tex.get());
    osg::ref_ptr<osgDB::Options> wo = new osgDB::Options("WriteImageHint=UseExternal");
    ASSERT_TRUE(osgDB::writeNodeFile(*q, dir.file("scene.osgt"), wo.get()));
    std::string out;
    ASSERT_EQ(runIn(dir.path(), speculaBin() + " info scene.osgt --json", &out,
                    "OSG_NOTIFY_LEVEL=FATAL OSG_FILE_PATH=" + test::shellQuote(images.path())),
              0)
        << out;
    nlohmann::json j = nlohmann::json::parse(out.substr(out.find('{')));
    EXPECT_EQ(j["counts"]["textures"], 1) << out;
    ASSERT_EQ(j["external_references"].size(), 1u) << out;
    EXPECT_EQ(j["external_references"][0]["status"], "loaded");
    EXPECT_EQ(j["external_references"][0]["resolved"], fs::canonical(images.file("tex.png")).string());
    // Without the search path the image is not found (and nothing else is searched).
    ASSERT_EQ(runIn(dir.path(), speculaBin() + " info scene.osgt --json", &out), 0) << out;
    EXPECT_NE(out.find("texture image 'tex.png' was not found"), std::string::npos) << out;
}

TEST(SecurityReferences, OutsideTheScenesFolderOnlyWithAllowExternalRefs) {
    test::TempDir dir, elsewhere;
    write(*quad(0.5f), elsewhere.file("far.osgt"));
    const std::string far = fs::canonical(elsewhere.file("far.osgt")).string();
    fs::create_directories(dir.file("sub"));
    writeProxyScene(dir.file("absolute.osgt"), far);
    write(*quad(0.5f), dir.file("up.osgt"));
    writeProxyScene(dir.file("sub/climb.osgt"), "../up.osgt");
    for (bool isolate : {true, false}) {
        Loaded a = load(dir.file("absolute.osgt"), isolate);
        EXPECT_EQ(a.triangles, 2u);
        EXPECT_NE(warningNaming(a, far).find("outside the scene's folder"), std::string::npos) << joined(a.warnings);
        EXPECT_NE(warningNaming(a, far).find("--allow-external-refs"), std::string::npos);
        Loaded c = load(dir.file("sub/climb.osgt"), isolate);
        EXPECT_EQ(c.triangles, 2u);
        EXPECT_NE(warningNaming(c, "../up.osgt").find("outside the scene's folder"), std::string::npos)
            << joined(c.warnings);
        Loaded aa = load(dir.file("absolute.osgt"), isolate, true);
        EXPECT_EQ(aa.triangles, 4u) << joined(aa.warnings) << aa.error;
        Loaded ca = load(dir.file("sub/climb.osgt"), isolate, true);
        EXPECT_EQ(ca.triangles, 4u) << joined(ca.warnings) << ca.error;
    }
    // The flag on the command line, for every verb that loads a scene.
    std::string out;
    ASSERT_EQ(runIn(dir.path(), speculaBin() + " info absolute.osgt --json", &out), 0) << out;
    EXPECT_NE(out.find("\"triangles\": 2"), std::string::npos) << out;
    EXPECT_NE(out.find("\"status\": \"refused\""), std::string::npos) << out;
    ASSERT_EQ(runIn(dir.path(), speculaBin() + " info absolute.osgt --json --allow-external-refs", &out), 0) << out;
    EXPECT_NE(out.find("\"triangles\": 4"), std::string::npos) << out;
    EXPECT_NE(out.find("\"resolved\": \"" + far + "\""), std::string::npos) << out;
    for (const std::string verb :
         {"render --out o.png", "inspect --pixel 1,1", "export-pov --out o.pov", "sweep --vary spp=1 --out o.md"}) {
        std::string v = verb.substr(0, verb.find(' ')), rest = verb.substr(verb.find(' '));
        EXPECT_EQ(
            runIn(dir.path(),
                  speculaBin() + " " + v + " absolute.osgt --width 8 --height 8 --allow-external-refs" + rest, &out),
            0)
            << verb << ": " << out;
        EXPECT_EQ(out.find("refused"), std::string::npos) << verb << ": " << out;
    }
    // A bad flag value is still caught: the switch takes none.
    EXPECT_EQ(runIn(dir.path(), speculaBin() + " info absolute.osgt --allow-external-refs=1", &out), 1) << out;
}

TEST(SecurityReferences, ReferenceCyclesStop) {
    test::TempDir dir;
    writeProxyScene(dir.file("a.osgt"), "b.osgt");
    writeProxyScene(dir.file("b.osgt"), "a.osgt");
    for (bool isolate : {true, false}) {
        Loaded l = load(dir.file("a.osgt"), isolate);
        ASSERT_TRUE(l.error.empty()) << l.error;
        EXPECT_EQ(l.triangles, 2u * 2u) << "a's quad and b's, once each";
        EXPECT_NE(joined(l.warnings).find("reference cycle"), std::string::npos) << joined(l.warnings);
    }
}

TEST(SecurityReferences, ScriptCallbacksAreRemovedAndListed) {
    test::TempDir dir;
    const std::string marker = dir.file("script-ran");
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("root");
    osg::ref_ptr<osg::Node> q = quad();
    osg::ref_ptr<osg::Script> script = new osg::Script("lua", "os.execute(\"touch '" + marker + "'\")");
    script->setName("payload");
    q->addUpdateCallback(new osg::ScriptNodeCallback(script.get(), "update"));
    root->addChild(q);
    write(*root, dir.file("scene.osgt"));
    for (bool isolate : {true, false}) {
        Loaded l = load(dir.file("scene.osgt"), isolate);
        ASSERT_TRUE(l.error.empty()) << l.error;
        ASSERT_EQ(l.report.scripts.size(), 1u) << (isolate ? "worker" : "in process");
        EXPECT_EQ(l.report.scripts[0].slot, "update");
        EXPECT_EQ(l.report.scripts[0].node, "root/quad");
        EXPECT_NE(l.report.scripts[0].script.find("lua"), std::string::npos);
        EXPECT_EQ(l.root->asGroup()->getChild(0)->getUpdateCallback(), nullptr) << "removed from the graph";
    }
    std::string out;
    ASSERT_EQ(runIn(dir.path(), speculaBin() + " info scene.osgt --json", &out), 0) << out;
    nlohmann::json j = nlohmann::json::parse(out.substr(out.find('{')));
    ASSERT_EQ(j["script_callbacks"].size(), 1u) << out;
    EXPECT_EQ(j["script_callbacks"][0]["removed"], true);
    ASSERT_EQ(j["not_traced"].size(), 1u) << out;
    EXPECT_EQ(j["not_traced"][0]["kind"], "script callback");
    EXPECT_EQ(j["not_traced"][0]["node"], "root/quad");
    EXPECT_FALSE(test::fileExists(marker));
}

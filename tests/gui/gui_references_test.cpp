// Scenes opened through the workbench's open path (the Load command that
// File > Open, a dropped file and the command line's scene push) go through
// the read policy like the CLI's: each attack fixture runs nothing and
// reaches no network, the log and the session's load report name the
// refused reference, and a local reference loads and renders. The Scene
// panel's "External references" section shows the report.
#include <gtest/gtest.h>
#include <imgui.h>

#include <filesystem>
#include <osgDB/WriteFile>

#include "core/scene/loader.h"
#include "panels/scene_tree_panel.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace fs = std::filesystem;
namespace util = ::specula::test;

RenderSettings small() {
    RenderSettings s;
    s.width = 48;
    s.height = 32;
    s.threads = 2;
    s.camera.eye = Vec3d{0, 0, 6};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    return s;
}

/// Opens `path` the way the workbench's menus and drops do (a Load command
/// executed by the session) and waits for the render.
bool openThroughWorkbench(Session& s, const std::string& path) {
    Commands cmd;
    cmd.load(path);
    s.execute(cmd);
    if (!s.state().doc || s.state().doc->path != path) return false;
    return s.waitForRender(60);
}

/// The log's warning line that names the reference (quoted), or empty.
std::string warningNaming(const AppState& app, const std::string& ref) {
    for (const LogEntry& e : app.log.entries())
        if (e.level == LogLevel::Warning && e.text.find("'" + ref + "'") != std::string::npos) return e.text;
    return {};
}

std::string logText(const AppState& app) {
    std::string s;
    for (const LogEntry& e : app.log.entries()) s += e.text + "\n";
    return s;
}

const ExternalReference* reportEntry(const AppState& app, const std::string& ref) {
    for (const ExternalReference& r : app.loadReport.references)
        if (r.name == ref) return &r;
    return nullptr;
}

/// Checks one refused reference everywhere the workbench reports it: the
/// log, the session's report, the Scene panel's rows; `why` is a word of
/// the reason. The scene's own quad still loaded.
void expectRefused(const AppState& app, const std::string& ref, const std::string& why) {
    ASSERT_TRUE(app.scene);
    EXPECT_EQ(app.scene->triangleCount(), 2u) << "the rest of the scene loads";
    const std::string w = warningNaming(app, ref);
    EXPECT_NE(w.find("refused"), std::string::npos) << logText(app);
    EXPECT_NE(w.find("root/proxy"), std::string::npos) << "names the node path: " << w;
    EXPECT_NE(w.find(why), std::string::npos) << w;
    const ExternalReference* r = reportEntry(app, ref);
    ASSERT_NE(r, nullptr) << "the session's load report lists " << ref;
    EXPECT_EQ(r->status, "refused");
    EXPECT_EQ(r->node, "root/proxy");
    EXPECT_NE(r->reason.find(why), std::string::npos) << r->reason;
    bool shown = false;
    for (const scene_tree_panel::ReferenceRow& row : scene_tree_panel::referenceRows(app.loadReport)) {
        if (row.heading.find(ref) == std::string::npos) continue;
        shown = row.status == "refused";
        bool reason = false, node = false;
        for (const std::string& d : row.details) {
            reason |= d.find("reason: ") == 0 && d.find(why) != std::string::npos;
            node |= d == "node: root/proxy";
        }
        EXPECT_TRUE(reason && node) << "the panel row gives the node path and the reason";
    }
    EXPECT_TRUE(shown) << "the Scene panel lists " << ref;
}

/// Runs the test in `dir`: OSG's tgz plugin runs its shell command in the
/// current folder, so that is where a marker would appear.
class InFolder {
public:
    explicit InFolder(const std::string& dir) : m_old(fs::current_path()) { fs::current_path(dir); }
    ~InFolder() { fs::current_path(m_old); }

private:
    fs::path m_old;
};

/// Draws the Scene panel (its references section opens by itself when
/// something was refused) for a few frames.
void drawScenePanel(AppState& app) {
    test::HeadlessImGui ui;
    Commands cmd;
    for (int f = 0; f < 3; ++f) ui.frame([&] { scene_tree_panel::draw(app, cmd); });
    EXPECT_TRUE(ui.windowDrawn("Scene"));
}

TEST(GuiReferences, ProxyNodeNamingALuaScriptRunsNothing) {
    util::TempDir dir;
    const std::string marker = dir.file("lua-ran");
    util::writeFileBytes(dir.file("payload.lua"), "os.execute(\"touch '" + marker + "'\")\n");
    ASSERT_TRUE(util::writeProxyScene(dir.file("scene.osgt"), "payload.lua"));
    Session s(small());
    ASSERT_TRUE(openThroughWorkbench(s, dir.file("scene.osgt"))) << logText(s.state());
    expectRefused(s.state(), "payload.lua", "script");
    EXPECT_FALSE(util::fileExists(marker));
    drawScenePanel(s.state());
    // File > Revert to file reads it again, through the same policy.
    Commands cmd;
    cmd.revertToFile();
    s.execute(cmd);
    ASSERT_TRUE(s.waitForRender(60));
    expectRefused(s.state(), "payload.lua", "script");
    EXPECT_FALSE(util::fileExists(marker));
}

TEST(GuiReferences, ShellInjectionThroughATgzFileNameRunsNothing) {
    util::TempDir dir;
    const std::string name = "a;touch pwned;b.tgz";
    util::writeFileBytes(dir.file(name), "not really an archive\n");
    ASSERT_TRUE(util::writeProxyScene(dir.file("scene.osgt"), name));
    InFolder here(dir.path());
    Session s(small());
    ASSERT_TRUE(openThroughWorkbench(s, dir.file("scene.osgt"))) << logText(s.state());
    expectRefused(s.state(), name, "archive");
    EXPECT_FALSE(util::fileExists(dir.file("pwned")));
}

TEST(GuiReferences, HttpReferenceSendsNoRequest) {
    util::LoopbackListener listener;
    ASSERT_GT(listener.port(), 0);
    util::TempDir dir;
    const std::string url = "http://127.0.0.1:" + std::to_string(listener.port()) + "/secret-request.osgt";
    ASSERT_TRUE(util::writeProxyScene(dir.file("scene.osgt"), url));
    Session s(small());
    ASSERT_TRUE(openThroughWorkbench(s, dir.file("scene.osgt"))) << logText(s.state());
    expectRefused(s.state(), url, "network address");
    EXPECT_EQ(listener.connections(), 0) << "no connection arrives";
}

TEST(GuiReferences, LocalProxyNodeLoadsAndRenders) {
    util::TempDir dir;
    fs::create_directories(dir.file("parts"));
    // The child quad lies beside the scene's own, so the image shows it.
    ASSERT_TRUE(osgDB::writeNodeFile(*util::geodeOf(util::makeQuad(1.5f, -1, 3.5f, 1, 0).get(), "child"),
                                     dir.file("parts/child.osgt")));
    ASSERT_TRUE(util::writeProxyScene(dir.file("with-child.osgt"), "parts/child.osgt"));
    ASSERT_TRUE(util::writeProxyScene(dir.file("without-child.osgt"), "parts/missing.osgt"));

    Session s(small());
    ASSERT_TRUE(openThroughWorkbench(s, dir.file("with-child.osgt"))) << logText(s.state());
    const AppState& app = s.state();
    EXPECT_EQ(app.scene->triangleCount(), 4u) << logText(app);
    bool childDrawn = false;
    for (const DrawableRecord& d : app.scene->drawables)
        childDrawn |= d.pathString().find("proxy") != std::string::npos && d.triangleCount == 2;
    EXPECT_TRUE(childDrawn) << "the child's triangles are under the ProxyNode";
    EXPECT_EQ(warningNaming(app, "parts/child.osgt"), "") << logText(app);
    const ExternalReference* r = reportEntry(app, "parts/child.osgt");
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->status, "loaded");
    EXPECT_EQ(r->resolved, fs::canonical(dir.file("parts/child.osgt")).string());
    EXPECT_EQ(r->node, "root/proxy");
    EXPECT_TRUE(r->reason.empty()) << r->reason;
    const std::vector<scene_tree_panel::ReferenceRow> rows = scene_tree_panel::referenceRows(app.loadReport);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].status, "loaded");
    EXPECT_EQ(rows[0].details.at(0), "resolved: " + r->resolved);
    // The workbench's image is the engine's render of the same file.
    std::string why;
    Image ref = test::engineRender(loadSceneFile(dir.file("with-child.osgt")).get(), "with-child", small());
    EXPECT_TRUE(test::sameImage(app.result, ref, &why)) << why;
    const Image withChild = app.result;

    // The same scene with the reference missing: the child's pixels are gone.
    ASSERT_TRUE(openThroughWorkbench(s, dir.file("without-child.osgt"))) << logText(app);
    EXPECT_EQ(app.scene->triangleCount(), 2u);
    ASSERT_NE(reportEntry(app, "parts/missing.osgt"), nullptr);
    EXPECT_EQ(reportEntry(app, "parts/missing.osgt")->status, "not found");
    EXPECT_FALSE(test::sameImage(app.result, withChild)) << "the child quad shows in the image";
}

TEST(GuiReferences, AGraphNotReadFromAFileHasNoReport) {
    util::TempDir dir;
    ASSERT_TRUE(util::writeProxyScene(dir.file("scene.osgt"), "payload.lua"));
    Session s(small());
    ASSERT_TRUE(openThroughWorkbench(s, dir.file("scene.osgt")));
    ASSERT_FALSE(s.state().loadReport.references.empty());
    // A graph handed to the session directly: the old file's report must not stay.
    ASSERT_TRUE(s.openGraph(util::geodeOf(util::makeQuad(-1, -1, 1, 1, 0).get(), "quad"), "in-memory"));
    EXPECT_TRUE(s.state().loadReport.references.empty());
    drawScenePanel(s.state());
}

}  // namespace
}  // namespace specula::gui

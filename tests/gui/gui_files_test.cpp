// Where files go: the in-app file dialog (folders, default names, the
// overwrite question, absolute paths) and the actions it runs (a failed
// write shows its error and keeps the old file).
#include <gtest/gtest.h>
#include <imgui.h>
#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "app/gui/file_actions.h"
#include "app/gui/file_dialog.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;

namespace specula::gui {
namespace {

void writeText(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

std::string readText(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

bool listed(const FileDialog& d, const std::string& name, bool folder) {
    for (const auto& e : d.entries())
        if (e.name == name && e.folder == folder) return true;
    return false;
}

TEST(GuiFiles, DialogNavigatesFoldersWithAbsolutePaths) {
    const std::string dir = fs::canonical(test::tempDir("dialog-nav")).string();
    fs::create_directories(dir + "/sub/deeper");
    writeText(dir + "/sub/a.png", "x");
    writeText(dir + "/sub/b.txt", "x");
    writeText(dir + "/top.png", "x");
    FileDialog d;
    d.open(FileAction::SaveImage, "Save image", FileDialog::Mode::Save, dir, "out.png", {".png"});
    EXPECT_TRUE(d.isOpen());
    EXPECT_EQ(d.folder(), dir);
    EXPECT_TRUE(listed(d, "sub", true));
    EXPECT_TRUE(listed(d, "top.png", false));
    ASSERT_TRUE(d.enter("sub"));
    EXPECT_EQ(d.folder(), dir + "/sub");
    EXPECT_TRUE(listed(d, "a.png", false));
    EXPECT_FALSE(listed(d, "b.txt", false)) << "the extension filter lets other files through";
    EXPECT_TRUE(listed(d, "deeper", true));
    EXPECT_EQ(d.target(), dir + "/sub/out.png");
    EXPECT_EQ(d.target()[0], '/');
    d.up();
    d.up();  // above the folder the dialog opened in: not only the scene's folder
    EXPECT_EQ(d.folder(), fs::path(dir).parent_path().string());
    EXPECT_FALSE(d.setFolder(dir + "/no-such-folder"));
    EXPECT_NE(d.error().find("no-such-folder"), std::string::npos);
    EXPECT_EQ(d.folder(), fs::path(dir).parent_path().string()) << "a bad folder moved the dialog";
    // A relative folder is shown absolute.
    ASSERT_TRUE(d.setFolder(dir + "/sub/deeper/.."));
    EXPECT_EQ(d.folder(), dir + "/sub");
    // Typing a folder name and accepting goes into it rather than choosing it.
    d.name() = "deeper";
    EXPECT_FALSE(d.accept());
    EXPECT_EQ(d.folder(), dir + "/sub/deeper");
}

TEST(GuiFiles, DialogAsksBeforeReplacingAFile) {
    const std::string dir = fs::canonical(test::tempDir("dialog-overwrite")).string();
    writeText(dir + "/old.png", "old");
    FileDialog d;
    d.open(FileAction::SaveImage, "Save image", FileDialog::Mode::Save, dir, "old.png", {".png"});
    EXPECT_FALSE(d.accept()) << "an existing file was chosen without asking";
    EXPECT_TRUE(d.confirmingOverwrite());
    EXPECT_TRUE(d.chosen().empty());
    d.declineOverwrite();
    EXPECT_FALSE(d.confirmingOverwrite());
    EXPECT_TRUE(d.chosen().empty());
    EXPECT_FALSE(d.accept());
    d.confirmOverwrite();
    EXPECT_EQ(d.chosen(), dir + "/old.png");
    // A new name is chosen at once.
    FileDialog n;
    n.open(FileAction::SaveImage, "Save image", FileDialog::Mode::Save, dir, "new.png", {".png"});
    EXPECT_TRUE(n.accept());
    EXPECT_FALSE(n.confirmingOverwrite());
    EXPECT_EQ(n.chosen(), dir + "/new.png");
    // Open mode: an existing file is chosen, a missing one is an error.
    FileDialog o;
    o.open(FileAction::OpenScene, "Open scene", FileDialog::Mode::Open, dir, "missing.osgt");
    EXPECT_FALSE(o.accept());
    EXPECT_FALSE(o.error().empty());
    o.name() = "old.png";
    EXPECT_TRUE(o.accept());
}

TEST(GuiFiles, DialogDrawsAsAModalPopup) {
    test::HeadlessImGui ui;
    FileDialog d;
    d.open(FileAction::ExportJobLog, "Export job log", FileDialog::Mode::Save, test::tempDir("dialog-draw"), "x.md");
    for (int i = 0; i < 3; ++i) ui.frame([&] { EXPECT_FALSE(d.draw()); });
    EXPECT_TRUE(ui.windowDrawn("Export job log"));
    d.close();
    for (int i = 0; i < 3; ++i) ui.frame([&] { d.draw(); });
    EXPECT_FALSE(ui.windowDrawn("Export job log"));
}

TEST(GuiFiles, DefaultNamesHoldTheSceneAndTheTime) {
    std::tm tm{};
    tm.tm_year = 2026 - 1900;
    tm.tm_mon = 11;
    tm.tm_mday = 18;
    tm.tm_hour = 17;
    tm.tm_min = 5;
    tm.tm_sec = 9;
    tm.tm_isdst = -1;
    const std::time_t t = std::mktime(&tm);
    EXPECT_EQ(defaultFileName("/a/b/glass.osgt", "render", ".png", t), "glass-render-20261218-170509.png");
    EXPECT_EQ(defaultFileName("", "bench", ".md", t), "untitled-bench-20261218-170509.md");

    RenderSettings rs;
    rs.width = 32;
    rs.height = 18;
    Session s(rs);
    test::loadAndRender(s, std::string(SPECULA_SOURCE_DIR) + "/scenes/glass.osgt");
    AppState& app = s.state();
    const std::time_t before = std::time(nullptr);
    openFileDialog(app, FileAction::SaveImage);
    const std::string name = app.fileDialog.name();
    EXPECT_EQ(name.rfind("glass-render-", 0), 0u) << name;
    EXPECT_EQ(name.substr(name.size() - 4), ".png");
    // The stamp is now (within the test's second or two).
    bool recent = false;
    for (std::time_t u = before - 1; u <= std::time(nullptr) + 1; ++u)
        recent |= defaultFileName(app.doc->path, "render", ".png", u) == name;
    EXPECT_TRUE(recent) << name;
    EXPECT_EQ(app.fileDialog.folder(), fs::current_path().string());
    EXPECT_EQ(app.fileDialog.mode(), FileDialog::Mode::Save);
    openFileDialog(app, FileAction::ExportBench);
    EXPECT_EQ(app.fileDialog.name().rfind("glass-bench-", 0), 0u);
    openFileDialog(app, FileAction::OpenScene);
    EXPECT_EQ(app.fileDialog.folder(), fs::canonical(std::string(SPECULA_SOURCE_DIR) + "/scenes").string());
    EXPECT_TRUE(listed(app.fileDialog, "mirror-lights.osgt", false));
    EXPECT_TRUE(listed(app.fileDialog, "generator", true)) << "Open lists the scene folder's subfolders";
}

TEST(GuiFiles, SaveImageWritesAndAFailedWriteKeepsTheOldFile) {
    RenderSettings rs;
    rs.width = 96;
    rs.height = 54;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    const std::string dir = fs::canonical(test::tempDir("dialog-write")).string();
    const std::string path = dir + "/render.png";
    ASSERT_EQ(runFileAction(s, FileAction::SaveImage, path), "");
    EXPECT_EQ(readImage(path).width, 96);
    EXPECT_EQ(s.state().outputFolder, dir) << "the next dialog does not start where this file went";
    // A write that fails part-way (the file-size limit stands for a full
    // disk): the error names the file, the old file is intact, no temporary is left.
    const std::string sentinel = "the old file";
    writeText(path, sentinel);
    const int code = specula::test::inChild([&] {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit cap {};
        getrlimit(RLIMIT_FSIZE, &cap);
        cap.rlim_cur = 1024;
        setrlimit(RLIMIT_FSIZE, &cap);
        const std::string error = runFileAction(s, FileAction::SaveImage, path);
        if (error.empty() || error.find(path) == std::string::npos) return 2;
        if (readText(path) != sentinel) return 3;
        size_t entries = 0;
        for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file();
        if (entries != 1) return 4;
        return 0;
    });
    EXPECT_EQ(code, 0) << "2: no error naming the file, 3: old file damaged, 4: a temporary left behind";
    EXPECT_EQ(readText(path), sentinel);
    // An impossible place: the error comes back for the dialog to show.
    EXPECT_NE(runFileAction(s, FileAction::SaveImage, dir + "/no-such-folder/x.png"), "");
}

TEST(GuiFiles, SaveSceneAsIsCheckedAndAtomic) {
    RenderSettings rs;
    rs.width = 64;
    rs.height = 36;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    const Image before = s.state().result;
    const std::string dir = fs::canonical(test::tempDir("dialog-scene")).string();
    const std::string first = dir + "/first.osgt";
    ASSERT_EQ(runFileAction(s, FileAction::SaveSceneAs, first), "");
    EXPECT_EQ(s.state().doc->path, first);
    const auto size = fs::file_size(first);
    // What was saved renders the same image.
    {
        Session again(rs);
        test::loadAndRender(again, first);
        std::string why;
        EXPECT_TRUE(test::sameImage(again.state().result, before, &why)) << why;
    }
    // A disk that fills one byte before the end: only the last write fails
    // (the flush at the end of the stream).
    const std::string path = dir + "/edited.osgt";
    const std::string sentinel = "the old scene";
    writeText(path, sentinel);
    const int code = specula::test::inChild([&] {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit cap {};
        getrlimit(RLIMIT_FSIZE, &cap);
        cap.rlim_cur = rlim_t(size - 1);
        setrlimit(RLIMIT_FSIZE, &cap);
        const std::string error = runFileAction(s, FileAction::SaveSceneAs, path);
        if (error.empty() || error.find(path) == std::string::npos) return 2;
        if (readText(path) != sentinel) return 3;
        size_t entries = 0;
        for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file();
        return entries == 2 ? 0 : 4;
    });
    EXPECT_EQ(code, 0) << "2: no error naming the file, 3: old file damaged, 4: a temporary left behind";
    EXPECT_EQ(readText(path), sentinel);
}

}  // namespace
}  // namespace specula::gui

// The workbench's scene save under faults: a write that fails part
// way (file size capped, as a full disk fails it) or a read-only folder must
// throw, keep the old scene file byte for byte, and leave no temporary file.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>

#include "app/gui/scene_edits.h"
#include "core/base/error.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

const char kOld[] = "#Ascii Scene\n# the scene saved before, which must survive\n";

size_t entries(const std::string& dir) {
    size_t n = 0;
    for (auto& e : fs::directory_iterator(dir)) n += !e.path().empty();
    return n;
}

}  // namespace

TEST(GuiHardening, SceneSaveThatFailsPartWayKeepsTheOldFile) {
    osg::ref_ptr<osg::Node> root = loadSceneFile(test::sourcePath("scenes/two-mirrors.osgt"));  // ~160 kB as .osgt
    test::TempDir dir;
    const std::string path = dir.file("scene.osgt");
    test::writeFileBytes(path, kOld);
    int code = test::inChild([&] {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit old {};
        getrlimit(RLIMIT_FSIZE, &old);
        struct rlimit cap = old;
        cap.rlim_cur = 8192;
        setrlimit(RLIMIT_FSIZE, &cap);
        bool threw = false;
        try {
            gui::saveSceneAtomic(root.get(), path);
        } catch (const Error& e) {
            threw = std::string(e.what()).find(path) != std::string::npos;
        }
        setrlimit(RLIMIT_FSIZE, &old);
        if (!threw) return 2;
        if (test::readFileBytes(path) != kOld) return 3;
        if (entries(dir.path()) != 1) return 4;
        gui::saveSceneAtomic(root.get(), path);  // with room again it saves
        return test::readFileBytes(path).size() > 100000 ? 0 : 5;
    });
    EXPECT_EQ(code, 0) << "2: no error naming the file; 3: the old scene was damaged; 4: a temporary file was left; "
                          "5: no save after the fault";
    EXPECT_TRUE(loadSceneFile(path)) << "the saved scene does not load";
}

TEST(GuiHardening, SceneSaveIntoReadOnlyFolderKeepsTheOldFile) {
    osg::ref_ptr<osg::Node> root = loadSceneFile(test::sourcePath("scenes/two-mirrors.osgt"));
    test::TempDir dir;
    const std::string ro = dir.file("readonly");
    fs::create_directory(ro);
    const std::string path = ro + "/scene.osgt";
    test::writeFileBytes(path, kOld);
    chmod(dir.path().c_str(), 0755);
    chmod(ro.c_str(), 0555);
    chmod(path.c_str(), 0644);
    int code = test::inChild([&] {
        // As root, permissions do not stop writes: the child drops to 'nobody'.
        if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) return 10;
        try {
            gui::saveSceneAtomic(root.get(), path);
        } catch (const Error& e) {
            return std::string(e.what()).find(path) != std::string::npos ? 0 : 2;
        }
        return 1;
    });
    EXPECT_EQ(code, 0) << "1: the save into a read-only folder succeeded; 2: the error does not name the file";
    EXPECT_EQ(test::readFileBytes(path), kOld);
    EXPECT_EQ(entries(ro), 1u) << "a temporary file was left";
}

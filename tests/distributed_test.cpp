// The distributed runs (dist/): a frame and a sweep over 3 MPI ranks give the
// single process's bytes and rows, shards + merge give the same rows, a rank
// killed mid-frame or mid-sweep loses nothing (its work is re-run and listed),
// a killed rank 0 makes the others stop with a message, and bad input on one
// rank is one message from rank 0. Every mpirun runs under `timeout`: a hang
// fails the test instead of the CI job. Small images: the machine is shared.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "core/base/image.h"
#include "test_util.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct ShellRun {
    int rc = -1;
    std::string out;  // stdout and stderr together
    double seconds = 0;
};

ShellRun sh(const std::string& command) {
    ShellRun r;
    auto t0 = std::chrono::steady_clock::now();
    FILE* p = popen(("OSG_NOTIFY_LEVEL=FATAL " + command + " 2>&1").c_str(), "r");
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    int status = pclose(p);
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

const std::string kBin = SPECULA_BINARY;
const std::string kScenes = std::string(SPECULA_SOURCE_DIR) + "/scenes/";
/// Three ranks on two cores; kept alive when one dies (Open MPI's
/// --enable-recovery, without which mpirun ends the job itself).
const std::string kMpirun = "timeout 120 mpirun --oversubscribe --allow-run-as-root --enable-recovery -n 3 ";

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

class Distributed : public ::testing::Test {
protected:
    void SetUp() override {
#if !SPECULA_TEST_HAVE_MPI
        GTEST_SKIP() << "this build has no MPI (mpi.h not found at configure time)";
#endif
#ifdef SPECULA_TEST_SANITIZED
        // Open MPI's own start-up allocations and shared-memory transport are not instrumented and
        // would be reported as Specula's; the plain build runs these tests.
        GTEST_SKIP() << "MPI runs are not tested under the sanitizers";
#endif
        SPECULA_REQUIRE_OR_SKIP(sh("command -v mpirun").rc == 0, "mpirun is not on PATH (openmpi-bin)");
        dir = fs::temp_directory_path() / ("specula-dist-" + std::to_string(getpid()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override {
        if (!dir.empty()) fs::remove_all(dir);
    }
    std::string at(const std::string& name) const {
        return (dir / name).string();
    }

    /// One process and 3 ranks render `scene`; the images must be the same
    /// bytes and floats, the ray counts the same, and the workers must have
    /// rendered tiles (else the comparison would prove nothing).
    void expectSameFrame(const std::string& scene, const std::string& flags) {
        ShellRun one = sh(kBin + " render " + kScenes + scene + " " + flags + " --threads 2 --out " + at("one.exr") +
                          " --timings " + at("one.json"));
        ASSERT_EQ(one.rc, 0) << one.out;
        ShellRun many = sh(kMpirun + kBin + " render " + kScenes + scene + " " + flags +
                           " --threads 1 --distributed --out " + at("many.exr") + " --timings " + at("many.json"));
        ASSERT_EQ(many.rc, 0) << many.out;
        // EXR keeps the floats (its header has a time stamp, so the files are compared pixel by pixel):
        // equal floats are equal bytes in any format written from them.
        specula::Image a = specula::readImage(at("one.exr")), b = specula::readImage(at("many.exr"));
        ASSERT_EQ(a.pixels.size(), b.pixels.size());
        size_t differ = 0;
        for (size_t i = 0; i < a.pixels.size(); ++i)
            differ +=
                !(a.pixels[i].x == b.pixels[i].x && a.pixels[i].y == b.pixels[i].y && a.pixels[i].z == b.pixels[i].z);
        EXPECT_EQ(differ, 0u) << scene << ": pixels whose floats differ";
        json j1 = json::parse(slurp(at("one.json"))), j3 = json::parse(slurp(at("many.json")));
        EXPECT_EQ(j1["rays"], j3["rays"]);
        ASSERT_EQ(j3["ranks"].size(), 3u);
        uint64_t tiles = 0, workerTiles = 0;
        for (const json& r : j3["ranks"]) {
            tiles += r["tiles"].get<uint64_t>();
            if (r["rank"] != 0) workerTiles += r["tiles"].get<uint64_t>();
            for (const char* k : {"host", "load_s", "build_s", "render_s", "idle_s", "rays"})
                EXPECT_TRUE(r.contains(k)) << k;
        }
        EXPECT_EQ(tiles, j3["distributed"]["tiles"].get<uint64_t>());
        EXPECT_GT(workerTiles, 0u) << "rank 0 rendered every tile; the test would not test the gather\n" << many.out;
        for (const char* k : {"queue_wait_s", "gather_s", "bytes_moved", "ranks", "reissued_tiles", "lost_ranks"})
            EXPECT_TRUE(j3["distributed"].contains(k)) << k;
    }

    fs::path dir;
};

const std::string kSweep = " --width 96 --height 64 --vary spp=1,2 --vary mip=off,trilinear --repeat 1 --threads 1";

/// Rows of two sweeps agree in everything but the times (and what follows from them).
void expectSameRows(const json& a, const json& b, const std::string& what) {
    ASSERT_EQ(a["rows"].size(), b["rows"].size()) << what;
    ASSERT_EQ(a["rows"].size(), 4u);
    for (size_t i = 0; i < a["rows"].size(); ++i)
        for (const char* k : {"settings", "varied", "rmse", "psnr", "max_error", "frac_over_1_255", "rays"})
            EXPECT_EQ(a["rows"][i][k], b["rows"][i][k]) << what << ": row " << i << " " << k;
    EXPECT_EQ(a["reference"]["rays"], b["reference"]["rays"]) << what;
    EXPECT_EQ(a["reference"]["settings"], b["reference"]["settings"]) << what;
}

}  // namespace

TEST_F(Distributed, FramesAreTheSingleProcessBytes) {
    expectSameFrame("mirror-lights.osgt", "--width 200 --height 120 --spp 4");
    expectSameFrame("glass.osgt", "--width 200 --height 120 --spp 4 --depth 4");
}

TEST_F(Distributed, SweepRowsEqualTheSingleProcessAndTheShards) {
    ShellRun one = sh(kBin + " sweep " + kScenes + "glass.osgt" + kSweep + " --out " + at("one.json"));
    ASSERT_EQ(one.rc, 0) << one.out;
    ShellRun many = sh(kMpirun + kBin + " sweep " + kScenes + "glass.osgt" + kSweep + " --out " + at("many.json"));
    ASSERT_EQ(many.rc, 0) << many.out;
    std::string parts;
    for (int i = 0; i < 3; ++i) {
        std::string part = at("part-" + std::to_string(i) + ".json");
        ShellRun s = sh(kBin + " sweep " + kScenes + "glass.osgt" + kSweep + " --shard " + std::to_string(i) +
                        "/3 --out " + part);
        ASSERT_EQ(s.rc, 0) << s.out;
        parts += " " + part;
    }
    ShellRun merge = sh(kBin + " merge" + parts + " --out " + at("merged.json"));
    ASSERT_EQ(merge.rc, 0) << merge.out;
    ASSERT_EQ(sh(kBin + " merge" + parts + " --out " + at("merged.md")).rc, 0);
    json j1 = json::parse(slurp(at("one.json"))), j3 = json::parse(slurp(at("many.json"))),
         jm = json::parse(slurp(at("merged.json")));
    expectSameRows(j1, j3, "3 ranks");
    expectSameRows(j1, jm, "3 shards merged");
    std::set<int> ranks;
    for (const json& r : j3["rows"]) {
        ranks.insert(r["rank"].get<int>());
        EXPECT_FALSE(r["host"].get<std::string>().empty());
        EXPECT_FALSE(r["machine"].get<std::string>().empty());
    }
    EXPECT_GT(ranks.size(), 1u) << "one rank ran every row";
    // The merged table has the single-process table's columns, then rank and host.
    std::string md = slurp(at("merged.md"));
    EXPECT_NE(md.find("| settings | time [s] | speed-up | rays | RMSE | PSNR [dB] | max error | > 1/255 | Pareto | "
                      "rank | host |"),
              std::string::npos)
        << md;
    // A missing part is refused, naming it.
    ShellRun missing = sh(kBin + " merge " + at("part-0.json") + " " + at("part-2.json") + " --out " + at("bad.md"));
    EXPECT_EQ(missing.rc, 1);
    EXPECT_NE(missing.out.find("shard 1 of 3 is missing"), std::string::npos) << missing.out;
    EXPECT_FALSE(fs::exists(at("bad.md")));
}

TEST_F(Distributed, BenchRowsEqualTheSingleProcessAndTheShards) {
    const std::string args = " bench " + kScenes + "mirror-lights.osgt " + kScenes +
                             "glass.osgt --accel embree,kdtree --threads 1 --width 96 --height 64 --repeat 1 --quiet";
    ShellRun one = sh(kBin + args + " --out " + at("one.json"));
    ASSERT_EQ(one.rc, 0) << one.out;
    ShellRun many = sh(kMpirun + kBin + args + " --out " + at("many.json"));
    ASSERT_EQ(many.rc, 0) << many.out;
    for (int i = 0; i < 2; ++i) {
        ShellRun s =
            sh(kBin + args + " --shard " + std::to_string(i) + "/2 --out " + at("part-" + std::to_string(i) + ".json"));
        ASSERT_EQ(s.rc, 0) << s.out;
    }
    ShellRun merge = sh(kBin + " merge " + at("part-0.json") + " " + at("part-1.json") + " --out " + at("merged.json"));
    ASSERT_EQ(merge.rc, 0) << merge.out;
    json j1 = json::parse(slurp(at("one.json")));
    for (const char* f : {"many.json", "merged.json"}) {
        json j = json::parse(slurp(at(f)));
        ASSERT_EQ(j["rows"].size(), 4u) << f;
        std::set<int> ranks;
        for (size_t i = 0; i < 4; ++i) {
            const json &a = j1["rows"][i], &b = j["rows"][i];
            EXPECT_EQ(a["scene"], b["scene"]) << f << " row " << i;
            EXPECT_EQ(a["settings"], b["settings"]) << f << " row " << i;
            EXPECT_EQ(a["rays"], b["rays"]) << f << " row " << i;
            EXPECT_EQ(b["label"].get<std::string>().rfind(a["label"].get<std::string>(), 0), 0u) << b["label"];
            EXPECT_FALSE(b["host"].get<std::string>().empty());
            EXPECT_FALSE(b["machine"].get<std::string>().empty());
            ranks.insert(b["rank"].get<int>());
        }
        if (std::string(f) == "many.json") EXPECT_GT(ranks.size(), 1u) << "one rank measured every row";
    }
}

TEST_F(Distributed, ARankKilledMidFrameLosesNoTile) {
    const std::string flags = "--width 480 --height 300 --spp 4";
    ASSERT_EQ(sh(kBin + " render " + kScenes + "glass.osgt " + flags + " --out " + at("one.png")).rc, 0);
    ShellRun r = sh(kMpirun + "-x SPECULA_DIST_TEST_SIGKILL_RANK=2 -x SPECULA_DIST_TIMEOUT=3 " + kBin + " render " +
                    kScenes + "glass.osgt " + flags + " --threads 1 --distributed --out " + at("many.png") +
                    " --timings " + at("many.json"));
    ASSERT_EQ(r.rc, 0) << r.out;
    EXPECT_NE(r.out.find("killing myself"), std::string::npos) << "the test hook did not fire:\n" << r.out;
    EXPECT_EQ(slurp(at("one.png")), slurp(at("many.png"))) << r.out;
    json j = json::parse(slurp(at("many.json")));
    EXPECT_EQ(j["distributed"]["lost_ranks"], json::array({2}));
    EXPECT_GT(j["distributed"]["reissued_tiles"].size(), 0u);
    EXPECT_TRUE(j["ranks"][2]["lost"].get<bool>());
    EXPECT_NE(r.out.find("re-ran"), std::string::npos) << r.out;
}

TEST_F(Distributed, ARankKilledMidSweepLosesNoRow) {
    ShellRun one = sh(kBin + " sweep " + kScenes + "glass.osgt" + kSweep + " --out " + at("one.json"));
    ASSERT_EQ(one.rc, 0) << one.out;
    // Rank 2 dies in the rows' queue (the second; the first is the reference's tiles) holding a row.
    ShellRun r = sh(
        kMpirun +
        "-x SPECULA_DIST_TEST_SIGKILL_RANK=2 -x SPECULA_DIST_TEST_SIGKILL_QUEUE=2 -x SPECULA_DIST_TEST_SIGKILL_AFTER=0 "
        "-x SPECULA_DIST_TIMEOUT=3 " +
        kBin + " sweep " + kScenes + "glass.osgt" + kSweep + " --out " + at("many.json"));
    ASSERT_EQ(r.rc, 0) << r.out;
    EXPECT_NE(r.out.find("killing myself"), std::string::npos) << "the test hook did not fire:\n" << r.out;
    expectSameRows(json::parse(slurp(at("one.json"))), json::parse(slurp(at("many.json"))), "rank 2 killed");
    EXPECT_NE(r.out.find("re-run after a rank was lost:"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("(rank 2)"), std::string::npos) << r.out;
    for (const json& row : json::parse(slurp(at("many.json")))["rows"]) EXPECT_NE(row["rank"], 2);
}

TEST_F(Distributed, RankZeroKilledTheOthersStopWithAMessage) {
    // Each rank's exit code is written by a shell around it (mpirun's own
    // status does not carry the workers' codes under --enable-recovery).
    const std::string wrap = "sh -c '\"$0\" \"$@\"; echo \"rank $OMPI_COMM_WORLD_RANK exit $?\"' ";
    ShellRun r =
        sh(kMpirun + "-x SPECULA_DIST_TEST_SIGKILL_RANK=0 -x SPECULA_DIST_TIMEOUT=3 " + wrap + kBin + " render " +
           kScenes + "glass.osgt --width 320 --height 200 --spp 4 --threads 1 --distributed --out " + at("x.png"));
    EXPECT_NE(r.rc, 124) << "mpirun hung:\n" << r.out;
    EXPECT_LT(r.seconds, 60) << r.out;
    EXPECT_NE(r.out.find("rank 0 exit 137"), std::string::npos) << r.out;  // SIGKILL
    for (int rank : {1, 2}) {
        EXPECT_NE(r.out.find("rank " + std::to_string(rank) + " exit 1"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("rank " + std::to_string(rank) + " on "), std::string::npos) << r.out;
    }
    EXPECT_NE(r.out.find("rank 0 has sent nothing for 3 s"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(at("x.png")));
}

TEST_F(Distributed, BadInputOnOneRankIsOneMessageFromRankZero) {
    // Rank 2 sees another folder (as a node with another file system would), where the scene is corrupt.
    fs::create_directories(dir / "good");
    fs::create_directories(dir / "bad");
    fs::copy_file(kScenes + "glass.osgt", dir / "good" / "s.osgt");
    std::ofstream(dir / "bad" / "s.osgt") << "not a scene\n";
    const std::string args = " render s.osgt --width 64 --height 48 --distributed --out " + at("x.png");
    ShellRun r = sh("timeout 120 mpirun --oversubscribe --allow-run-as-root -n 2 -wdir " + (dir / "good").string() +
                    " " + kBin + args + " : -n 1 -wdir " + (dir / "bad").string() + " " + kBin + args);
    EXPECT_NE(r.rc, 0) << r.out;
    EXPECT_NE(r.rc, 124) << "mpirun hung:\n" << r.out;
    size_t first = r.out.find("specula render: error: rank 2 on ");
    EXPECT_NE(first, std::string::npos) << r.out;
    EXPECT_NE(r.out.find("s.osgt"), std::string::npos) << r.out;
    const size_t lineEnd = r.out.find('\n', first);
    EXPECT_EQ(r.out.find("error:", lineEnd), std::string::npos) << "more than one message:\n" << r.out;
    EXPECT_FALSE(fs::exists(at("x.png")));
}

TEST(DistributedCli, SeveralRanksWithoutDistributedIsRefused) {
    // What a launcher's environment says is enough: no MPI is started.
    ShellRun r = sh("OMPI_COMM_WORLD_SIZE=3 OMPI_COMM_WORLD_RANK=0 " + kBin + " render " + kScenes +
                    "glass.osgt --out /tmp/specula-never.png");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.out.find("add --distributed"), std::string::npos) << r.out;
#if !SPECULA_TEST_HAVE_MPI
    ShellRun d = sh(kBin + " render " + kScenes + "glass.osgt --distributed --out /tmp/specula-never.png");
    EXPECT_EQ(d.rc, 1);
    EXPECT_NE(d.out.find("this build has no MPI"), std::string::npos) << d.out;
#endif
}

// The renderer's concurrency: the thread pool, renders cancelled at every
// point, and several renders of one prepared scene at once. Run under
// ThreadSanitizer by scripts/ci_hardening.sh (ctest -R 'Concurrency|...').
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "core/base/error.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

RenderSettings smallSettings(int threads) {
    RenderSettings s;
    s.width = 48;
    s.height = 32;
    s.depth = 2;
    s.threads = threads;
    s.tileSize = 8;
    return s;
}

const PreparedScene& twoMirrors() {
    static PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/two-mirrors.osgt"), smallSettings(1));
    return ps;
}

bool sameImage(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) return false;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        if (!(a.pixels[i] == b.pixels[i])) return false;
    return true;
}

}  // namespace

TEST(ThreadPoolConcurrency, EveryIndexExactlyOnceOverManyRounds) {
    ThreadPool pool(4);
    for (size_t count : {size_t(0), size_t(1), size_t(3), size_t(4), size_t(5), size_t(97), size_t(1000)}) {
        for (int round = 0; round < 20; ++round) {
            std::vector<std::atomic<int>> hits(count);
            std::atomic<int> badWorker{0};
            pool.parallelFor(count, [&](size_t i, int worker) {
                hits[i].fetch_add(1, std::memory_order_relaxed);
                if (worker < 0 || worker >= pool.size()) badWorker = 1;
            });
            for (size_t i = 0; i < count; ++i) ASSERT_EQ(hits[i].load(), 1) << "count " << count << " index " << i;
            EXPECT_EQ(badWorker.load(), 0);
        }
    }
}

TEST(ThreadPoolConcurrency, TwoPoolsDrivenFromTwoThreads) {
    ThreadPool a(2), b(3);
    std::atomic<long> sumA{0}, sumB{0};
    auto drive = [](ThreadPool& p, std::atomic<long>& sum) {
        for (int r = 0; r < 50; ++r) p.parallelFor(200, [&](size_t i, int) { sum += long(i); });
    };
    std::thread ta(drive, std::ref(a), std::ref(sumA));
    std::thread tb(drive, std::ref(b), std::ref(sumB));
    ta.join();
    tb.join();
    EXPECT_EQ(sumA.load(), 50L * 199 * 200 / 2);
    EXPECT_EQ(sumB.load(), 50L * 199 * 200 / 2);
}

TEST(ThreadPoolConcurrency, CreateAndDestroyRepeatedly) {
    for (int i = 0; i < 30; ++i) {
        ThreadPool p(1 + i % 4);
        std::atomic<int> n{0};
        if (i % 3) p.parallelFor(size_t(i), [&](size_t, int) { ++n; });
        EXPECT_EQ(n.load(), i % 3 ? i : 0);
    }
}

TEST(RenderDeterminism, SameImageOnOneTwoAndFourThreads) {
    RenderSettings s = smallSettings(1);
    ThreadPool p1(1), p2(2), p4(4);
    Image ref = renderPrepared(twoMirrors(), s, p1).image;
    EXPECT_TRUE(sameImage(ref, renderPrepared(twoMirrors(), s, p2).image));
    EXPECT_TRUE(sameImage(ref, renderPrepared(twoMirrors(), s, p4).image));
}

TEST(RenderConcurrency, ThreeRendersOfOnePreparedSceneAtOnce) {
    // Embree lets many threads trace a committed scene at once: three
    // renders, each with its own pool, share the scene and its BVH.
    RenderSettings s = smallSettings(2);
    ThreadPool ref(1);
    Image expected = renderPrepared(twoMirrors(), s, ref).image;
    std::vector<Image> got(3);
    std::vector<std::thread> threads;
    for (int i = 0; i < 3; ++i)
        threads.emplace_back([&, i] {
            ThreadPool pool(2);
            got[size_t(i)] = renderPrepared(twoMirrors(), s, pool).image;
        });
    for (auto& t : threads) t.join();
    for (const Image& g : got) EXPECT_TRUE(sameImage(expected, g));
}

// A render cancelled before it starts, after the first tile, half way and at
// the last tile; after each, the same pool renders the full image again, the
// same as an uncancelled one.
TEST(RenderCancel, CancelledAtEveryStageThenRendersAgain) {
    RenderSettings s = smallSettings(2);
    ThreadPool pool(2);
    Image expected = renderPrepared(twoMirrors(), s, pool).image;
    const int tiles = int(centreFirstTiles(s.width, s.height, s.tileSize).size());
    for (int cancelAfter : {0, 1, tiles / 2, tiles - 1, tiles}) {
        std::atomic<bool> cancel{cancelAfter == 0};
        std::atomic<int> done{0};
        RenderControl control;
        control.cancel = &cancel;
        control.onTile = [&](const TileRect&, int) {
            if (++done >= cancelAfter) cancel = true;
        };
        RenderOutcome r = renderPrepared(twoMirrors(), s, pool, control);
        if (cancelAfter == 0) {
            EXPECT_FALSE(r.completed);
            EXPECT_EQ(done.load(), 0) << "no tile may start once cancelled";
        } else if (cancelAfter < tiles - 1) {
            // The workers stop at the next tile boundary: at most one more
            // tile per worker than asked for.
            EXPECT_FALSE(r.completed) << "cancel after " << cancelAfter;
            EXPECT_LE(done.load(), cancelAfter + pool.size());
        }
        EXPECT_LE(done.load(), tiles);
        RenderOutcome again = renderPrepared(twoMirrors(), s, pool);
        EXPECT_TRUE(again.completed);
        EXPECT_TRUE(sameImage(expected, again.image)) << "after cancelling at " << cancelAfter;
    }
}

TEST(RenderCancel, CancelFromAnotherThreadWhileRendering) {
    RenderSettings s = smallSettings(2);
    s.width = 160;
    s.height = 120;
    ThreadPool pool(2);
    for (int delayMs : {0, 1, 5}) {
        std::atomic<bool> cancel{false};
        std::atomic<int> tilesDone{0};
        RenderControl control;
        control.cancel = &cancel;
        control.onTile = [&](const TileRect&, int) { ++tilesDone; };
        std::thread canceller([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(delayMs));
            cancel = true;
        });
        RenderOutcome r = renderPrepared(twoMirrors(), s, pool, control);
        canceller.join();
        const int tiles = int(centreFirstTiles(s.width, s.height, s.tileSize).size());
        EXPECT_LE(tilesDone.load(), tiles);
        EXPECT_EQ(r.completed, tilesDone.load() == tiles);
    }
    // The pool still works.
    RenderOutcome r = renderPrepared(twoMirrors(), smallSettings(2), pool);
    EXPECT_TRUE(r.completed);
}

TEST(LoaderConcurrency, GuardedLoadsFromTwoThreadsWhileRendering) {
    // The guarded loader starts its child while other threads run (the
    // workbench loads on the UI thread while its renderer works): both loads
    // must succeed. The child is re-executed at once after the fork, so this
    // holds under the sanitizers too, whose runtimes' locks a bare forked
    // copy could inherit held.
    RenderSettings s = smallSettings(2);
    ThreadPool pool(2);
    std::atomic<bool> stop{false};
    std::thread renderer([&] {
        while (!stop) renderPrepared(twoMirrors(), s, pool);
    });
    std::vector<std::thread> loaders;
    std::atomic<int> ok{0};
    for (int i = 0; i < 2; ++i)
        loaders.emplace_back([&] {
            for (int k = 0; k < 3; ++k) {
                osg::ref_ptr<osg::Node> n = loadSceneFile(test::sourcePath("scenes/two-mirrors.osgt"));
                if (n) ++ok;
            }
        });
    for (auto& t : loaders) t.join();
    stop = true;
    renderer.join();
    EXPECT_EQ(ok.load(), 6);
}

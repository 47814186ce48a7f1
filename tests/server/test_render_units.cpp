// The parts of server-side rendering that need no server: the image cache's
// byte bound and recency, the render queue's admission, the waits for a
// cloud's build, the Accept header, which cloud and how many of its samples
// an image takes.

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <thread>

#include "core/image/image_quantization.h"
#include "protocol/parameter_error.h"
#include "server/render/build_waits.h"
#include "server/render/image_cache.h"
#include "server/render/render_params.h"
#include "server/render/render_queue.h"

namespace mcvr::server {
namespace {

std::shared_ptr<const RenderedImage> imageOf(size_t bytes) {
    auto image = std::make_shared<RenderedImage>();
    image->bytes.assign(bytes, 'x');
    return image;
}

using namespace std::chrono_literals;

TEST(BuildWaits, EachWaitEndsOnceWhenSettledOrAtItsDeadline) {
    BuildWaits waits(2ms);
    std::atomic<bool> built{false};
    std::promise<void> settled;
    std::promise<BuildWaits::GiveUp> expired;
    std::atomic<int> calls{0};
    waits.add(
        BuildWaits::Clock::now() + 60s,
        [&] {
            if (!built) return false;
            ++calls;
            settled.set_value();
            return true;
        },
        [&](BuildWaits::GiveUp) { ++calls; });
    waits.add(
        BuildWaits::Clock::now() + 20ms, [] { return false; },
        [&](BuildWaits::GiveUp why) {
            ++calls;
            expired.set_value(why);
        });
    EXPECT_EQ(expired.get_future().get(), BuildWaits::GiveUp::Deadline);
    EXPECT_EQ(waits.size(), 1u);
    built = true;
    settled.get_future().get();
    std::this_thread::sleep_for(20ms);  // a wait that ended is not polled again
    EXPECT_EQ(calls, 2);
    EXPECT_EQ(waits.size(), 0u);
}

TEST(BuildWaits, StoppingGivesUpTheWaitsAndLaterOnesAtOnce) {
    BuildWaits waits(2ms);
    std::vector<BuildWaits::GiveUp> why;
    std::mutex mutex;
    auto record = [&](BuildWaits::GiveUp w) {
        std::lock_guard lock(mutex);
        why.push_back(w);
    };
    waits.add(
        BuildWaits::Clock::now() + 60s, [] { return false; }, record);
    waits.stop();
    waits.add(
        BuildWaits::Clock::now() + 60s, [] { return false; }, record);
    waits.stop();  // a second stop is harmless
    ASSERT_EQ(why.size(), 2u);
    EXPECT_EQ(why[0], BuildWaits::GiveUp::Stopping);
    EXPECT_EQ(why[1], BuildWaits::GiveUp::Stopping);
}

TEST(ImageCache, EvictsTheLeastRecentlyUsedToStayWithinItsBytes) {
    ImageCache cache(300);
    cache.insert("a", imageOf(99));  // 100 bytes with the key
    cache.insert("b", imageOf(99));
    cache.insert("c", imageOf(99));
    EXPECT_EQ(cache.bytes(), 300u);
    ASSERT_NE(cache.find("a"), nullptr);  // a is now the most recent
    cache.insert("d", imageOf(99));       // evicts b
    EXPECT_EQ(cache.find("b"), nullptr);
    EXPECT_NE(cache.find("a"), nullptr);
    EXPECT_NE(cache.find("c"), nullptr);
    EXPECT_NE(cache.find("d"), nullptr);
    EXPECT_EQ(cache.entries(), 3u);
    cache.insert("big", imageOf(400));  // larger than the bound: not kept, nothing evicted
    EXPECT_EQ(cache.find("big"), nullptr);
    EXPECT_EQ(cache.entries(), 3u);
    cache.insert("a", imageOf(199));  // replaces a, and evicts what no longer fits
    EXPECT_LE(cache.bytes(), 300u);
    EXPECT_EQ(cache.find("a")->bytes.size(), 199u);
}

// A render queue's deadline `d` from now.
RenderQueue::Clock::time_point in(RenderQueue::Clock::duration d) {
    return RenderQueue::Clock::now() + d;
}

// Returns once a request waits in `queue`'s line.
void untilOneWaits(const RenderQueue& queue) {
    while (queue.waiting() == 0) std::this_thread::sleep_for(1ms);
}

TEST(RenderQueue, RefusesWhenTheLineIsFullAndGivesUpAtTheDeadline) {
    RenderQueue queue(1, 1);
    RenderQueue::Refusal why;
    auto first = queue.acquire(in(1s), &why);
    ASSERT_TRUE(first);
    EXPECT_EQ(queue.running(), 1);
    // One may wait; its deadline passes while the slot is held.
    EXPECT_FALSE(queue.acquire(in(20ms), &why));
    EXPECT_EQ(why, RenderQueue::Refusal::Deadline);
    // While one waits, the next finds the line full at once.
    std::thread waiter([&] {
        RenderQueue::Refusal w;
        EXPECT_TRUE(queue.acquire(in(10s), &w));
    });
    untilOneWaits(queue);
    EXPECT_FALSE(queue.acquire(in(10s), &why));
    EXPECT_EQ(why, RenderQueue::Refusal::Full);
    { auto released = std::move(first); }  // frees the slot for the waiter
    waiter.join();
    EXPECT_EQ(queue.running(), 0);
}

TEST(RenderQueue, ClosingWakesTheWaitersAndRefusesLaterRequests) {
    RenderQueue queue(1, 4);
    RenderQueue::Refusal why;
    auto held = queue.acquire(in(1s), &why);
    ASSERT_TRUE(held);
    RenderQueue::Refusal waiterWhy = RenderQueue::Refusal::None;
    RenderQueue::Clock::time_point woke;
    std::thread waiter([&] {
        EXPECT_FALSE(queue.acquire(in(10min), &waiterWhy));
        woke = RenderQueue::Clock::now();
    });
    untilOneWaits(queue);
    const auto closed = RenderQueue::Clock::now();
    queue.close();
    waiter.join();
    EXPECT_EQ(waiterWhy, RenderQueue::Refusal::Closed);
    // Woken by close(), not by its ten-minute deadline.
    EXPECT_LT(woke - closed, 30s);
    // Even with a free slot, a closed queue admits nobody.
    { auto released = std::move(held); }
    EXPECT_FALSE(queue.acquire(in(1s), &why));
    EXPECT_EQ(why, RenderQueue::Refusal::Closed);
}

TEST(RenderParams, AcceptPicksTheHighestQualityFormat) {
    EXPECT_EQ(protocol::formatForAccept("image/png"), ImageFormat::Png);
    EXPECT_EQ(protocol::formatForAccept("image/x-exr, image/png"), ImageFormat::Exr);
    EXPECT_EQ(protocol::formatForAccept("image/png;q=0.4, image/jpeg;q=0.9"), ImageFormat::Jpeg);
    EXPECT_EQ(protocol::formatForAccept("image/webp, image/*;q=0.8"), ImageFormat::Png);
    EXPECT_EQ(protocol::formatForAccept("image/jpeg;q=0"), std::nullopt);
    EXPECT_EQ(protocol::formatForAccept("text/html, application/json"), std::nullopt);
}

TEST(RenderParams, CanonicalFormIgnoresSpellingButNotValues) {
    const RenderLimits limits;
    const auto a = parseRenderParams({{"azimuth", "30"}, {"brightness", "1/8"}}, "", limits);
    const auto b = parseRenderParams({{"azimuth", "30.0"}, {"brightness", "0.125"}}, "", limits);
    const auto c =
        parseRenderParams({{"azimuth", "30.000001"}, {"brightness", "0.125"}}, "", limits);
    EXPECT_EQ(a.canonical(100), b.canonical(100));
    EXPECT_NE(a.canonical(100), c.canonical(100));
    EXPECT_NE(a.canonical(100), a.canonical(101));
}

TEST(RenderParams, ResidualAsAskedElseTheServersDefaultForXRayOnly) {
    RenderLimits limits;
    const auto cloudOf = [&](const protocol::Query& q) {
        return parseRenderParams(q, "", limits).cloud(limits).residual;
    };
    constexpr int kAuto = protocol::CloudParams::kAutoResidual;
    EXPECT_EQ(cloudOf({}), 0);
    EXPECT_EQ(cloudOf({{"residual", "4"}}), 4);
    EXPECT_EQ(cloudOf({{"residual", "auto"}}), kAuto);
    limits.residual = kAuto;
    EXPECT_EQ(cloudOf({}), kAuto);
    EXPECT_EQ(cloudOf({{"residual", "0"}}), 0);
    EXPECT_EQ(cloudOf({{"mode", "shaded"}}), 0);  // the default falls back to plain
    EXPECT_EQ(cloudOf({{"mode", "depth"}}), 0);
    EXPECT_THROW(cloudOf({{"mode", "depth"}, {"residual", "2"}}), protocol::ParameterError);
    EXPECT_THROW(cloudOf({{"residual", "1"}}), protocol::ParameterError);
    EXPECT_THROW(cloudOf({{"residual", "plain"}}), protocol::ParameterError);
}

TEST(RenderParams, AResidualAutoCountIsKnownFromTheHeaderAlone) {
    const RenderLimits limits;
    const auto plain = parseRenderParams({{"width", "64"}, {"height", "64"}}, "", limits);
    const auto residual =
        parseRenderParams({{"width", "128"}, {"height", "128"}, {"residual", "2"}}, "", limits);
    const auto small =
        parseRenderParams({{"width", "64"}, {"height", "64"}, {"residual", "2"}}, "", limits);
    const auto counted = parseRenderParams({{"samples", "1000"}, {"residual", "2"}}, "", limits);
    EXPECT_EQ(plain.knownSamples(plain.cloud(limits)), samplesForOneGrayLevel({64, 64}));
    EXPECT_EQ(residual.knownSamples(residual.cloud(limits)), std::nullopt);
    EXPECT_EQ(counted.knownSamples(counted.cloud(limits)), 1000u);
    EXPECT_NE(residual.canonical(std::nullopt), residual.canonical(1000));

    CloudHeader header;
    header.sampleCount = 1u << 24;
    EXPECT_EQ(plain.samplesFor(header), samplesForOneGrayLevel({64, 64}));
    header.residual = ResidualFields{};
    header.residual->factor = 2;
    header.residual->densityMass = 10.0;
    header.residual->positiveMass = 1.5;
    header.residual->negativeMass = 0.5;
    EXPECT_NEAR(double(residual.samplesFor(header)),
                std::ceil(double(samplesForOneGrayLevel({128, 128})) * 0.04), 1.0);
    // 64^2 asks for fewer than the first chunk, which holds one sign only.
    ASSERT_LT(double(samplesForOneGrayLevel({64, 64})) * 0.04, double(header.chunkSamples));
    EXPECT_EQ(small.samplesFor(header), uint64_t(header.chunkSamples) + 1);
    header.sampleCount = 100;
    EXPECT_EQ(residual.samplesFor(header), 100u);
    EXPECT_EQ(counted.samplesFor(header), 100u);
}

}  // namespace
}  // namespace mcvr::server

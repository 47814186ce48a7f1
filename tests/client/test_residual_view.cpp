// A residual cloud's stream into the client: a real server on loopback,
// the real client library. The first image is the projection of the coarse
// grid's preview, the next the exact coarse projection, the final one is the offline residual image
// of the same prefix and unbiased against the exact reference, the target error stops the stream at
// the residual's budget, and resumes keep the coarse grid.

#include <fstream>

#include <gtest/gtest.h>

#include "client/orbit_view.h"
#include "client/received_chunks.h"
#include "client/view_session.h"
#include "core/cloud/chunk_file.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/coarse_preview.h"
#include "core/image/image_io.h"
#include "core/image/image_metrics.h"
#include "core/image/image_quantization.h"
#include "core/reference/reference_image.h"
#include "core/render/coarse_projection.h"
#include "core/render/residual_film.h"
#include "core/sampling/residual_choice.h"
#include "core/volume_io/open_volume.h"
#include "server/cache/cloud_identity.h"
#include "tests/client/view_session_names.h"
#include "tests/server/server_fixture.h"
#include "tests/support/block_bias.h"

namespace mcvr::test {
namespace {

// A smooth blob with grain on it, zero near the border: both residual signs
// have mass, and the coarse part has no ramp at the border for the coarse
// projection's one ray a pixel to miss.
void writeGrainyBlob(const std::filesystem::path& dir) {
    std::vector<double> v;
    for (int k = 0; k < 18; ++k)
        for (int j = 0; j < 20; ++j)
            for (int i = 0; i < 24; ++i) {
                const double x = (i - 11.5) / 9, y = (j - 9.5) / 8, z = (k - 8.5) / 7;
                const double r2 = x * x + y * y + z * z;
                const uint32_t h =
                    uint32_t(i * 73856093) ^ uint32_t(j * 19349663) ^ uint32_t(k * 83492791);
                v.push_back(r2 < 1.0 ? std::floor(100 * (1 - r2)) + double(h % 17) : 0.0);
            }
    writeFile(dir / "grain.raw", encodeSamples(v, ScalarType::UInt8));
    writeFile(dir / "grain.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 24 20 18\nspacings: 1 1 1\n"
              "encoding: raw\ndata file: grain.raw\n");
}

class ResidualView : public ServerFixture {
  protected:
    void SetUp() override {
        ServerFixture::SetUp();
        writeGrainyBlob(dataDir);
    }

    ViewSettings settings(const std::string& dir, bool perspective = false) {
        ViewSettings v;
        v.size = {64, 48};
        v.view.azimuthDeg = 30.0;
        v.view.elevationDeg = 20.0;
        if (perspective) {
            v.view.perspective = true;
            v.view.fovDeg = 40.0;
        }
        v.outDir = out.path() / dir;
        return v;
    }

    /// A server whose every stream connection ends after `frames` frames,
    /// and the request of the whole cloud that resumes up to `reconnects`
    /// times. One frame unacknowledged at a time: each frame then leaves once
    /// the last one's ack is in, so no ack reaches the closed socket (whose
    /// reset would discard a frame before it is read).
    StreamRequest startServerDroppingAfter(int frames, int reconnects) {
        server::HttpServerLimits limits = testLimits();
        limits.dropStreamAfterFrames = frames;
        limits.streamMaxUnackedFrames = 1;
        startServer(limits);
        StreamRequest req = request(SampleCountStop{kMaxSamples});
        req.maxReconnects = reconnects;
        return req;
    }

    StreamRequest request(StopRule stop, int factor = 2) {
        StreamRequest r;
        r.url = client::StreamUrl::parse("http://127.0.0.1:" + std::to_string(port) +
                                         "/api/v1/volumes/grain");
        r.cloud.volume = "grain";
        r.cloud.samples = kCloudSamples;
        r.cloud.residual = factor;
        r.stop = stop;
        r.targetIntervalMs = 20;
        r.timeout = std::chrono::seconds(20);
        return r;
    }

    std::filesystem::path cloudFile(const std::string& hash) const {
        return cacheDir / "clouds" / (hash + ".mcpc");
    }

    /// The offline residual image of the first `samples` of the cached cloud.
    ResidualFilm offline(const std::string& hash, uint64_t samples, const ViewSettings& v) {
        CloudReader reader(cloudFile(hash));
        const PointCloud cloud = readCloud(reader, samples);
        const Camera camera(reader.header().volume, v.view, v.size);
        ResidualFilm film(reader.header(), v.film(),
                          coarseProjection(*reader.coarse(), reader.header(), camera));
        film.addSamples(cloud, 0, cloud.size(), camera);
        return film;
    }

    std::vector<double> exactImage(const ViewSettings& v) {
        auto source = openVolume(dataDir / "grain.nhdr");
        const auto volume = readAll(*source);
        return referenceImage(*volume, KernelType::Tent, Camera(volume->info(), v.view, v.size))
            .intensity;
    }

    void expectUnbiased(const ProgressiveView& view, const std::string& hash);

    /// The first `samples` of the cloud streamed into a view of `v`, every
    /// frame kept in `received` as a window's store keeps them.
    SessionResult streamKeeping(const ViewSettings& v, uint64_t samples,
                                client::ReceivedChunks& received) {
        ProgressiveView view(v);
        ViewSession session(request(SampleCountStop{samples}), view);
        session.keepChunks(received);
        return session.run();
    }

    TempDir out;
};

TEST_F(ResidualView, TheFirstImageIsThePreviewsAndTheNextTheCoarseProjection) {
    startServer();
    for (bool perspective : {false, true}) {
        SCOPED_TRACE(perspective ? "perspective" : "orthographic");
        const ViewSettings v = settings(perspective ? "p" : "o", perspective);
        ProgressiveView view(v);
        std::vector<float> first;
        ViewSession session(request(SampleCountStop{20000}), view, [&](const auto&) {
            if (first.empty() && view.hasCoarse() && view.samples() == 0)
                first = view.residualFilm()->intensity();
        });
        const SessionResult r = session.run();
        ASSERT_FALSE(first.empty()) << "no image of the coarse grid alone";
        CloudReader reader(cloudFile(r.cloud));
        const Camera camera(reader.header().volume, v.view, v.size);
        const std::vector<double> coarse =
            coarseProjection(*reader.coarse(), reader.header(), camera);
        ASSERT_EQ(first.size(), coarse.size());
        for (size_t i = 0; i < coarse.size(); ++i)
            ASSERT_NEAR(first[i], coarse[i], 1e-6 * (1.0 + std::abs(coarse[i]))) << i;
        // The preview's image, then the coarse image, both at no samples.
        const CoarseGrid preview =
            reduceCoarseGrid(*reader.coarse(), previewSpacing(*reader.coarse()));
        const ResidualFilm previewFilm(reader.header(), v.film(),
                                       coarsePreviewProjection(preview, reader.header(), camera));
        EXPECT_EQ(firstFrameFile(v.outDir), "frame_00_0.png");
        EXPECT_EQ(readImage8((v.outDir / "frame_00_0.png").string()).data, previewFilm.pixels());
        EXPECT_EQ(readImage8((v.outDir / "frame_01_0.png").string()).data,
                  quantize(first, v.size, v.brightness));
        EXPECT_GT(r.previewBytes, kFrameHeaderBytes + kMinPreviewSectionBytes);
        EXPECT_GT(r.coarseBytes, kFrameHeaderBytes);
        EXPECT_EQ(r.frames, r.arrivals.size());
        ASSERT_GE(r.arrivals.size(), 2u);
        EXPECT_EQ(r.arrivals[0].samples, 0u);
        EXPECT_EQ(r.arrivals[0].bytes, r.previewBytes);
        EXPECT_EQ(r.arrivals[1].bytes, r.previewBytes + r.coarseBytes);
    }
}

// The residual estimate of `image` against the exact residual image: the
// reference less the coarse part integrated by the reference's own rule.
// The coarse projection's one ray a pixel differs from that rule by its own
// error, which is deterministic and tested where it is made; the whole
// image is checked against the reference within both errors together.
void ResidualView::expectUnbiased(const ProgressiveView& view, const std::string& hash) {
    const ViewSettings& v = view.settings();
    const std::vector<float> image = view.residualFilm()->intensity();
    CloudReader reader(cloudFile(hash));
    const Camera camera(reader.header().volume, v.view, v.size);
    const std::vector<double> coarse = coarseProjection(*reader.coarse(), reader.header(), camera);
    const std::vector<double> exactCoarse = coarseImage(*reader.coarse(), reader.header(), camera);
    const std::vector<double> exact = exactImage(v);
    std::vector<float> estimate(image.size());
    std::vector<double> exactResidual(image.size());
    for (size_t i = 0; i < image.size(); ++i) {
        estimate[i] = float(double(image[i]) - coarse[i]);
        exactResidual[i] = exact[i] - exactCoarse[i];
    }
    const std::vector<double> se = view.residualFilm()->standardErrors();
    const auto blocks = blockZScores(estimate, exactResidual, se, v.size);
    ASSERT_GE(blocks.size(), 6u);
    for (const BlockZ& b : blocks) EXPECT_LT(std::abs(b.z), 4.0) << b.x << "," << b.y;
    const double measured = rmsDifferenceGray(estimate, exactResidual, v.size, v.brightness);
    const double estimated = view.estimatedRmsGray();
    EXPECT_NEAR(measured / estimated, 1.0, 0.1) << measured << " measured, " << estimated;
    std::vector<float> coarseFloat(coarse.begin(), coarse.end());
    const double rule = rmsDifferenceGray(coarseFloat, exactCoarse, v.size, v.brightness);
    EXPECT_LT(rmsDifferenceGray(image, exact, v.size, v.brightness),
              1.1 * std::hypot(estimated, rule));
}

TEST_F(ResidualView, TheFinalImageIsTheOfflineOneAndUnbiased) {
    startServer();
    uint64_t bytes = 0;
    // Three counts orthographic, the whole cloud in perspective.
    for (const auto& [samples, perspective] :
         {std::pair{uint64_t(150000), false}, std::pair{uint64_t(400000), false},
          std::pair{kMaxSamples, false}, std::pair{kMaxSamples, true}}) {
        SCOPED_TRACE(std::to_string(samples) + (perspective ? " perspective" : ""));
        const ViewSettings v =
            settings("final" + std::to_string(samples) + (perspective ? "p" : ""), perspective);
        ProgressiveView view(v);
        const SessionResult r = ViewSession(request(SampleCountStop{samples}), view).run();
        EXPECT_EQ(r.samples, wholeChunkEnd(kCloudSamples, samples));
        bytes += r.bytes;
        ASSERT_TRUE(view.hasCoarse());
        const std::vector<float> image = view.residualFilm()->intensity();
        EXPECT_EQ(image, offline(r.cloud, r.samples, v).intensity());
        expectUnbiased(view, r.cloud);
        // final.exr is that image, value for value.
        view.writeFinal();
        EXPECT_EQ(readImageFloat((v.outDir / "final.exr").string()).data, image);
    }
    // Every byte the server sent, the coarse frames' too.
    EXPECT_EQ(metric("mcvr_stream_bytes_sent_total"), double(bytes));
}

// residual=auto streams what the server measures cheapest, as
// chooseResidualFor measures it: a residual cloud of the grainy blob, the
// plain cloud of isolated spikes; the view follows the cloud it gets.
TEST_F(ResidualView, AutoStreamsTheCloudTheServerChooses) {
    std::vector<double> spikes(16 * 16 * 16, 0.0);
    for (size_t i = 37; i < spikes.size(); i += 293) spikes[i] = 240.0;
    writeFile(dataDir / "spikes.raw", encodeSamples(spikes, ScalarType::UInt8));
    writeFile(dataDir / "spikes.nhdr",
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 16 16\nencoding: raw\n"
              "data file: spikes.raw\n");
    startServer();
    for (const std::string name : {"grain", "spikes"}) {
        const ViewSettings v = settings("auto-" + name);
        ProgressiveView view(v);
        StreamRequest req = request(SampleCountStop{20000}, CloudParams::kAutoResidual);
        req.url = client::StreamUrl::parse("http://127.0.0.1:" + std::to_string(port) +
                                           "/api/v1/volumes/" + name);
        req.cloud.volume = name;
        const SessionResult r = ViewSession(req, view).run();
        ASSERT_TRUE(r.header) << name;
        auto volume = openVolume(dataDir / (name + ".nhdr"));
        CloudParams plain = req.cloud;
        plain.residual = 0;
        const ResidualChoice choice = chooseResidualFor(
            *volume, server::preprocessOptions(rounded(plain), volume->info()), plain.image);
        EXPECT_EQ(r.header->residual ? r.header->residual->factor : 0, choice.best().factor)
            << name << ": " << describeCandidate(choice.best());
        EXPECT_EQ(name == "grain", r.header->residual.has_value()) << name;
        EXPECT_EQ(r.coarseBytes > 0, r.header->residual.has_value()) << name;
        EXPECT_GT(view.estimatedRmsGray(), 0.0) << name;
    }
}

TEST_F(ResidualView, TheTargetErrorStopsAtTheResidualsBudget) {
    startServer();
    const ViewSettings v = settings("target");
    const double gray = 0.5;
    const TargetErrorStop stop{gray, v.size.width, v.size.height, v.brightness};
    ProgressiveView view(v);
    StreamRequest req = request(stop);
    req.targetErrorGray = gray;
    const SessionResult r = ViewSession(req, view).run();
    ASSERT_TRUE(r.header);
    const uint64_t budget = sampleBudget(stop, *r.header);
    // The residual needs (D/F)^2 of a plain cloud's samples.
    ASSERT_LT(budget, sampleBudget(stop) / 2);
    ASSERT_LT(budget, kCloudSamples / 2);
    EXPECT_LE(r.samples, wholeChunkEnd(kCloudSamples, budget));
    EXPECT_LE(view.estimatedRmsGray(), gray * 1.05);
    EXPECT_GT(view.estimatedRmsGray(), 0.0);
    EXPECT_TRUE(r.reason == DoneReason::StopRuleMet || r.reason == DoneReason::Stopped)
        << reasonName(r.reason);
}

TEST_F(ResidualView, AResumedStreamKeepsItsCoarseGridAndEverySample) {
    // Preview, coarse grid and one frame of chunks on the first connection.
    const StreamRequest req = startServerDroppingAfter(3, 3);
    const ViewSettings v = settings("resume");
    ProgressiveView view(v);
    const SessionResult r = ViewSession(req, view).run();
    EXPECT_EQ(r.reason, DoneReason::EndOfCloud);
    EXPECT_EQ(r.samples, kCloudSamples);
    EXPECT_GE(r.reconnects, 1);
    // One preview and one coarse frame: the resumed connections sent chunks only.
    ChunkFile file(cloudFile(r.cloud));
    EXPECT_EQ(r.coarseBytes, kFrameHeaderBytes + file.readCoarseSection().size());
    CloudReader reader(cloudFile(r.cloud));
    EXPECT_EQ(r.previewBytes,
              kFrameHeaderBytes + encodePreviewSection(reader.header(), *reader.coarse()).size());
    EXPECT_EQ(view.residualFilm()->intensity(), offline(r.cloud, r.samples, v).intensity());
}

TEST_F(ResidualView, ACoarseFrameSentAgainIsAcceptedAndChangesNothing) {
    // Every connection ends after its preview and coarse frames: each
    // resume from sample 0 brings them again, until the client gives up.
    const StreamRequest req = startServerDroppingAfter(2, 2);
    const ViewSettings v = settings("again");
    ProgressiveView view(v);
    std::string what;
    try {
        ViewSession(req, view).run();
    } catch (const ProtocolError& e) {
        ADD_FAILURE() << "a coarse frame sent again was refused: " << e.what();
    } catch (const Error& e) {
        what = e.what();
    }
    EXPECT_NE(what.find("gave up after 2 attempts"), std::string::npos) << what;
    EXPECT_TRUE(view.hasCoarse());
    EXPECT_EQ(view.samples(), 0u);
    // One preview and one coarse frame, however often they came.
    EXPECT_EQ(firstFrameFile(v.outDir), "frame_00_0.png");
    std::ifstream csv(v.outDir / "frames.csv");
    int lines = 0;
    for (std::string line; std::getline(csv, line);) ++lines;
    EXPECT_EQ(lines, 3);
}

TEST_F(ResidualView, TheTurnedWindowDrawsCoarseAndResidualAtItsNewView) {
    startServer();
    const ViewSettings v = settings("orbit");
    client::ReceivedChunks received;
    const SessionResult r = streamKeeping(v, 200000, received);
    ASSERT_TRUE(received.coarse());
    client::OrbitView orbit(*r.header, received, v, 10.0);
    orbit.drag(40, -20);  // 20 degrees of azimuth, -10 of elevation
    while (orbit.update()) {
    }
    EXPECT_EQ(orbit.samples(), r.samples);
    ViewSettings turned = v;
    turned.view = orbit.view();
    EXPECT_EQ(turned.view.azimuthDeg, 50.0);
    ASSERT_NE(orbit.residualImage(), nullptr);
    EXPECT_EQ(orbit.residualImage()->intensity(), offline(r.cloud, r.samples, turned).intensity());
    EXPECT_THROW(orbit.image(), ArgumentError);
}

// A window on a slow link has the preview long before the coarse grid (a
// few KB against about a MB): it shows the preview's projection, turns it
// with drags, and changes to the exact coarse image once the grid is in.
TEST_F(ResidualView, TheWindowShowsThePreviewUntilTheCoarseGridComes) {
    startServer();
    const ViewSettings v = settings("preview-window");
    client::ReceivedChunks received;
    const SessionResult r = streamKeeping(v, 20000, received);
    ASSERT_TRUE(received.preview());
    ASSERT_TRUE(received.coarse());

    client::ReceivedChunks early;
    early.setCloud(*r.header);
    EXPECT_THROW(client::OrbitView(*r.header, early, v, 10.0), ArgumentError);
    early.setPreview(*received.preview());
    client::OrbitView orbit(*r.header, early, v, 10.0);
    const auto previewAt = [&](const ViewParams& at) {
        const Camera camera(r.header->volume, at, v.size);
        return ResidualFilm(*r.header, v.film(),
                            coarsePreviewProjection(*received.preview(), *r.header, camera))
            .pixels();
    };
    EXPECT_TRUE(orbit.showsPreview());
    EXPECT_EQ(orbit.samples(), 0u);
    EXPECT_EQ(orbit.pixels(), previewAt(v.view));
    EXPECT_FALSE(orbit.update());

    orbit.drag(40, -20);
    EXPECT_TRUE(orbit.update());
    EXPECT_TRUE(orbit.showsPreview());
    EXPECT_EQ(orbit.pixels(), previewAt(orbit.view()));
    EXPECT_NE(orbit.pixels(), previewAt(v.view));

    early.setCoarse(*received.coarse());
    EXPECT_TRUE(orbit.update());
    EXPECT_FALSE(orbit.showsPreview());
    const Camera camera(r.header->volume, orbit.view(), v.size);
    ASSERT_NE(orbit.residualImage(), nullptr);
    EXPECT_EQ(
        orbit.residualImage()->intensity(),
        ResidualFilm(*r.header, v.film(), coarseProjection(*received.coarse(), *r.header, camera))
            .intensity());
}

TEST_F(ResidualView, AShadedOrDepthViewOfAResidualCloudIsRefused) {
    ViewSettings v = settings("shaded");
    v.mode = RenderMode::Depth;
    ProgressiveView view(v);
    CloudHeader h;
    h.formatVersion = 3;
    h.residual = ResidualFields{};
    try {
        view.setCloud(h);
        ADD_FAILURE() << "a depth-cued view took a residual cloud";
    } catch (const ArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("without --residual"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace mcvr::test

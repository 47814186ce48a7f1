// The server's small parts on their own: request targets and what they
// refuse, Range headers, If-None-Match, the cloud identity (which must equal
// the header preprocess() writes), the lock file, names, the catalogue's
// NIfTI files and metrics.

#include <set>

#include <gtest/gtest.h>

#include "core/sampling/preprocess.h"
#include "core/volume/volume_hash.h"
#include "protocol/cloud_query.h"
#include "protocol/parameter_error.h"
#include "server/app/server_metrics.h"
#include "server/cache/cloud_download.h"
#include "server/cache/cloud_identity.h"
#include "server/cache/file_lock.h"
#include "server/catalogue/volume_catalogue.h"
#include "server/net/byte_range.h"
#include "server/net/json_error.h"
#include "server/net/request_target.h"
#include "tests/core/volume/dicom_test_slice.h"
#include "tests/core/volume/nifti_test_file.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/support/test_volumes.h"

namespace mcvr::server {
namespace {

int statusOf(const std::string& target) {
    try {
        parseTarget(target);
        return 200;
    } catch (const HttpError& e) {
        return int(e.status());
    }
}

TEST(RequestTarget, SplitsAndDecodes) {
    const RequestTarget t = parseTarget("/api/v1/volumes/a%20b?samples=1M&seed=7&x=a+b%26c");
    EXPECT_EQ(t.segments, (std::vector<std::string>{"api", "v1", "volumes", "a b"}));
    EXPECT_EQ(t.query.at("samples"), "1M");
    EXPECT_EQ(t.query.at("seed"), "7");
    EXPECT_EQ(t.query.at("x"), "a b&c");
    EXPECT_TRUE(parseTarget("/").segments.empty());
    EXPECT_EQ(parseTarget("/healthz/").segments, std::vector<std::string>{"healthz"});
}

TEST(RequestTarget, RefusesEveryWayOutOfAFolder) {
    for (const char* bad :
         {"/api/v1/volumes/..", "/api/v1/volumes/../../etc/passwd", "/api/v1/volumes/%2e%2e",
          "/api/v1/volumes/%2E%2e/x", "/api/v1/volumes/.", "/api/v1/volumes/a%2Fb",
          "/api/v1/volumes/%2Fetc%2Fpasswd", "/api/v1/volumes/a%5Cb", "/api/v1/volumes/a%00b",
          "/api/v1/volumes/%zz", "/x%4", "http://example.com/healthz", "*", ""})
        EXPECT_EQ(statusOf(bad), 400) << bad;
    EXPECT_EQ(statusOf("/a?x=1&x=2"), 400);
    EXPECT_EQ(statusOf("/api/v1/volumes/engine..v2"), 200);  // dots inside a name are fine
}

TEST(ByteRange, ParsesTheThreeFormsAndRefusesWhatIsOutside) {
    using K = RangeRequest::Kind;
    auto r = parseRange("bytes=0-99", 1000);
    EXPECT_EQ(r.kind, K::Partial);
    EXPECT_EQ(r.range.first, 0u);
    EXPECT_EQ(r.range.length, 100u);
    r = parseRange("bytes=900-", 1000);
    EXPECT_EQ(r.range.first, 900u);
    EXPECT_EQ(r.range.length, 100u);
    r = parseRange("bytes=-10", 1000);
    EXPECT_EQ(r.range.first, 990u);
    EXPECT_EQ(r.range.length, 10u);
    r = parseRange("bytes=-5000", 1000);  // a suffix longer than the file is the file
    EXPECT_EQ(r.range.first, 0u);
    EXPECT_EQ(r.range.length, 1000u);
    r = parseRange("bytes=990-5000", 1000);  // cut at the end
    EXPECT_EQ(r.range.length, 10u);
    EXPECT_EQ(parseRange("bytes=1000-", 1000).kind, K::Unsatisfiable);
    EXPECT_EQ(parseRange("bytes=-0", 1000).kind, K::Unsatisfiable);
    for (const char* ignored : {"bytes=0-1,5-9", "items=0-9", "bytes=9-1", "bytes=a-b", "bytes=5"})
        EXPECT_EQ(parseRange(ignored, 1000).kind, K::Whole) << ignored;
}

TEST(CloudDownload, IfNoneMatchComparesWeaklyAndAcceptsLists) {
    const std::string tag = "\"0123\"";
    EXPECT_TRUE(noneMatchHits("\"0123\"", tag));
    EXPECT_TRUE(noneMatchHits("W/\"0123\"", tag));
    EXPECT_TRUE(noneMatchHits("\"x\", \"0123\"", tag));
    EXPECT_TRUE(noneMatchHits("*", tag));
    EXPECT_FALSE(noneMatchHits("\"01234\"", tag));
    EXPECT_FALSE(noneMatchHits("0123", tag));
}

TEST(CloudParams, IdentityIsTheHeaderPreprocessWrites) {
    auto volume = test::makeLumpyVolume(9, 7, 5);
    const std::string volumeHash = hashVolume(*volume);
    for (const char* method : {"mc", "qmc", "hybrid"}) {
        for (const char* kernel : {"box", "tent"}) {
            const protocol::CloudParams p = protocol::parseCloudQuery(
                {{"method", method}, {"kernel", kernel}, {"samples", "3000"}, {"seed", "5"}},
                1 << 20);
            const PointCloud cloud = preprocess(*volume, preprocessOptions(p, volume->info()));
            EXPECT_EQ(
                cloudIdentity(volume->info(), volumeHash, preprocessOptions(p, volume->info()))
                    .contentHash(),
                cloud.header().contentHash())
                << method << " " << kernel;
        }
    }
}

TEST(CloudParams, ChunkLayoutIsPartOfTheIdentity) {
    auto volume = test::makeLumpyVolume(9, 7, 5);
    const std::string volumeHash = hashVolume(*volume);
    const std::vector<std::map<std::string, std::string>> layouts = {
        {},
        {{"coding", "plain"}},
        {{"chunks", "1K..4K"}, {"precision", "1/8"}},
        {{"size", "64x64"}, {"max_zoom", "2"}},
        {{"chunks", "8K"}, {"coding", "plain"}}};
    std::set<std::string> hashes, canonical;
    for (auto query : layouts) {
        query["samples"] = "10000";
        const protocol::CloudParams p = protocol::parseCloudQuery(query, 1 << 20);
        const PreprocessOptions o = preprocessOptions(p, volume->info());
        const PointCloud cloud = preprocess(*volume, o);
        const std::string hash = cloudIdentity(volume->info(), volumeHash, o).contentHash();
        EXPECT_EQ(hash, cloud.header().contentHash()) << p.canonical();
        hashes.insert(hash);
        canonical.insert(p.canonical());
    }
    EXPECT_EQ(hashes.size(), layouts.size());
    EXPECT_EQ(canonical.size(), layouts.size());
    // The defaults are what `preprocess --chunk-schedule 4K..16K` writes.
    const PreprocessOptions d =
        preprocessOptions(protocol::parseCloudQuery({}, 1 << 20), volume->info());
    EXPECT_EQ(d.coding, ChunkCoding::Set);
    EXPECT_EQ(d.precision, kDefaultPrecision);
    EXPECT_EQ(ChunkSizes({d.chunkSchedule, d.chunkSamples}).toString(), "4K..16K");
    // An image target gives the precision its finest pixel needs.
    const protocol::CloudParams sized =
        protocol::parseCloudQuery({{"size", "64x64"}, {"max_zoom", "2"}}, 1 << 20);
    EXPECT_EQ(preprocessOptions(sized, volume->info()).precision,
              precisionForImages(volume->info(), ImageTarget{64, 64, 2.0}));
}

TEST(CloudParams, RefusesBadValuesNamingTheParameter) {
    auto messageOf = [](std::map<std::string, std::string> q) -> std::string {
        try {
            protocol::parseCloudQuery(q, 1 << 20);
        } catch (const protocol::ParameterError& e) {
            EXPECT_NE(std::string(e.what()).find("'" + e.name() + "'"), std::string::npos);
            return e.what();
        }
        return "";
    };
    EXPECT_NE(messageOf({{"samples", "lots"}}).find("'samples'"), std::string::npos);
    EXPECT_NE(messageOf({{"samples", "2M"}}).find("limit"), std::string::npos);
    EXPECT_NE(messageOf({{"method", "magic"}}).find("'method'"), std::string::npos);
    EXPECT_NE(messageOf({{"kernel", "gauss"}}).find("'kernel'"), std::string::npos);
    EXPECT_NE(messageOf({{"seed", "-1"}}).find("'seed'"), std::string::npos);
    EXPECT_NE(messageOf({{"colour", "red"}}).find("'colour'"), std::string::npos);
    EXPECT_NE(messageOf({{"chunks", "many"}}).find("'chunks'"), std::string::npos);
    EXPECT_NE(messageOf({{"chunks", "16..64K"}}).find("at least 256"), std::string::npos);
    EXPECT_NE(messageOf({{"coding", "zip"}}).find("'coding'"), std::string::npos);
    EXPECT_NE(messageOf({{"precision", "1/3"}}).find("'precision'"), std::string::npos);
    EXPECT_NE(messageOf({{"precision", "1/8"}, {"size", "64x64"}}).find("not both"),
              std::string::npos);
    EXPECT_NE(messageOf({{"coding", "plain"}, {"precision", "1/8"}}).find("coding=set"),
              std::string::npos);
    EXPECT_NE(messageOf({{"max_zoom", "2"}}).find("needs size"), std::string::npos);
    EXPECT_NE(messageOf({{"size", "64x64"}, {"max_zoom", "0.5"}}).find("'max_zoom'"),
              std::string::npos);
    EXPECT_EQ(protocol::parseCloudQuery({{"method", "qmc"}, {"samples", "1000"}}, 1 << 20).samples,
              1023u);
}

TEST(FileLock, ExcludesASecondHolderUntilReleased) {
    test::TempDir dir;
    const auto path = dir / "x.lock";
    std::optional<FileLock> first = FileLock::tryLock(path);
    ASSERT_TRUE(first);
    EXPECT_FALSE(FileLock::tryLock(path));  // a second open file in this process
    std::atomic<bool> stop{true};
    EXPECT_FALSE(FileLock::lock(path, stop));  // a waiter told to stop gives up
    first.reset();
    EXPECT_TRUE(FileLock::tryLock(path));
    EXPECT_THROW(FileLock::tryLock(dir / "missing" / "x.lock"), Error);
}

TEST(VolumeCatalogue, SafeNames) {
    for (const char* ok : {"engine", "CT_head-2", "a.b", "x"})
        EXPECT_TRUE(VolumeCatalogue::isSafeName(ok)) << ok;
    for (const char* bad : {"", ".hidden", "..", "a/b", "a b", "a\\b", "é", "a%2Fb"})
        EXPECT_FALSE(VolumeCatalogue::isSafeName(bad)) << bad;
    EXPECT_FALSE(VolumeCatalogue::isSafeName(std::string(129, 'a')));
}

TEST(VolumeCatalogue, OffersNiftiFiles) {
    test::TempDir dir;
    const std::string samples(size_t(test::kNx * test::kNy * test::kNz * 2), '\1');
    test::NiftiFile nifti;
    nifti.write(dir, "head.nii.gz", samples);
    nifti.version = 2;
    nifti.write(dir, "knee.nii", samples);
    nifti.dim = {4, test::kNx, test::kNy, test::kNz, 2};
    nifti.write(dir, "series.nii", samples + samples);
    VolumeCatalogue catalogue(dir.path());
    const std::vector<CatalogueVolume> volumes = catalogue.list();
    ASSERT_EQ(volumes.size(), 2u);
    EXPECT_EQ(volumes[0].name, "head");
    EXPECT_EQ(volumes[1].name, "knee");
    EXPECT_EQ(volumes[1].info.dims, (std::array<int64_t, 3>{test::kNx, test::kNy, test::kNz}));
    EXPECT_EQ(volumes[1].files.size(), 1u);
    const auto skipped = catalogue.skipped();
    ASSERT_EQ(skipped.size(), 1u);
    EXPECT_NE(skipped.begin()->second.find("dim[4]"), std::string::npos) << skipped.begin()->second;
}

TEST(VolumeCatalogue, OffersADicomFolderAsOneVolume) {
    test::TempDir dir;
    const auto folder = dir / "chest_ct";
    std::filesystem::create_directories(folder);
    for (int k = 0; k < 3; ++k) {
        test::DicomSlice s;
        s.position.z = 1.5 * k;
        s.pixels = std::string(size_t(s.rows * s.columns * 2), '\1');
        writeDicomSlice(folder / ("s" + std::to_string(k) + ".dcm"), s, k);
    }
    VolumeCatalogue catalogue(dir.path());
    const std::vector<CatalogueVolume> volumes = catalogue.list();
    ASSERT_EQ(volumes.size(), 1u);
    EXPECT_EQ(volumes[0].name, "chest_ct");
    EXPECT_EQ(volumes[0].info.dims, (std::array<int64_t, 3>{5, 4, 3}));
    EXPECT_EQ(volumes[0].info.spacing.z, 1.5);
    EXPECT_EQ(volumes[0].files.size(), 4u);  // the folder and its slices
    EXPECT_TRUE(catalogue.skipped().empty());
}

TEST(ServerMetrics, PrometheusTextWithCumulativeHistogram) {
    ServerMetrics m;
    m.http.request("/healthz", 200, 0.0002);
    m.http.request("/healthz", 200, 0.03);
    m.http.request("/x", 404, 10.0);
    m.http.connectionClosed("timeout");
    const std::string t = m.text();
    EXPECT_NE(t.find("# TYPE mcvr_http_requests_total counter"), std::string::npos);
    EXPECT_NE(t.find("mcvr_http_requests_total{route=\"/healthz\",status=\"200\"} 2\n"),
              std::string::npos);
    EXPECT_NE(t.find("mcvr_http_request_duration_seconds_bucket{le=\"0.0005\"} 1\n"),
              std::string::npos);
    EXPECT_NE(t.find("mcvr_http_request_duration_seconds_bucket{le=\"0.05\"} 2\n"),
              std::string::npos);
    EXPECT_NE(t.find("mcvr_http_request_duration_seconds_bucket{le=\"+Inf\"} 3\n"),
              std::string::npos);
    EXPECT_NE(t.find("mcvr_http_request_duration_seconds_count 3\n"), std::string::npos);
    EXPECT_NE(t.find("mcvr_http_connections_closed_total{reason=\"timeout\"} 1\n"),
              std::string::npos);
}

}  // namespace
}  // namespace mcvr::server

// Cloud files made to crash a reader: header JSON nested far deeper than any
// header, under a correct CRC, is refused as corrupt before anything dumps,
// copies or compares it (each of which recurses once per level), and a
// number no double holds is malformed JSON rather than an escaping exception.

#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "tests/core/cloud/cloud_fixtures.h"
#include "tests/support/hostile_files.h"

namespace mcvr {
namespace {

std::string readError(const std::string& file) {
    return test::cloudErrorOf([&] {
        std::istringstream in(file);
        CloudReader reader(in, "deep.mcpc");
    });
}

TEST(HostileClouds, HeaderOfNestedArraysIsRefusedNotDumped) {
    const std::string message = readError(test::cloudFileWithHeader(test::nestedArrays(100000)));
    test::expectMentions(
        message, {"deep.mcpc", "header JSON", "deeper than 16 levels", "the file is corrupted"});
}

TEST(HostileClouds, DeepExtraFieldInAValidHeaderIsRefused) {
    std::string json = nlohmann::json(test::makeHeader(20)).dump();
    json.insert(1, "\"deep\":" + test::nestedArrays(100000) + ",");
    const std::string message = readError(test::cloudFileWithHeader(json, 1));
    test::expectMentions(message, {"deep.mcpc", "deeper than 16 levels"});
}

TEST(HostileClouds, HeaderNumberBeyondADoubleIsMalformedJson) {
    std::string json = nlohmann::json(test::makeHeader(20)).dump();
    json.insert(1, "\"huge\":1e766,");
    const std::string message = readError(test::cloudFileWithHeader(json, 1));
    test::expectMentions(message, {"deep.mcpc", "header JSON is malformed", "1e766"});
}

TEST(HostileClouds, ExtraFieldsUpToTheCapStillRead) {
    std::string json = nlohmann::json(test::makeHeader(0)).dump();
    json.insert(1, "\"deep\":" + test::nestedArrays(15) + ",");
    std::istringstream in(test::cloudFileWithHeader(json, 1));
    CloudReader reader(in, "deep.mcpc");
    EXPECT_EQ(reader.header().extra.at("deep"), test::nestedArrays(15));
}

TEST(HostileClouds, AHeaderTooDeepToReadIsNeverWritten) {
    CloudHeader h = test::makeHeader(0);
    h.extra["deep"] = test::nestedArrays(40);
    const std::string message = test::cloudErrorOf([&] { (void)encodeFileHeader(h); });
    test::expectMentions(message, {"cannot write a point cloud", "deeper than 16 levels"});
}

}  // namespace
}  // namespace mcvr

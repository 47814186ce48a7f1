#pragma once
// The server's JSON error shape as the tests check it: every refusal is
// `{"error": {"code": ..., "message": ...}}` with its status, and the message
// names what to change (server/README.md, "Errors").

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/server/http_test_client.h"

namespace mcvr::test {

/// Expects `r` to be the error `code` with `status`, as JSON, its message
/// non-empty and holding `inMessage`.
inline void expectError(const HttpReply& r, int status, const std::string& code,
                        const std::string& inMessage = "") {
    EXPECT_EQ(r.status, status) << r.body;
    ASSERT_EQ(r.header("content-type"), "application/json") << r.body;
    const nlohmann::json j = nlohmann::json::parse(r.body);
    EXPECT_EQ(j["error"]["code"], code) << r.body;
    const std::string message = j["error"]["message"].get<std::string>();
    EXPECT_FALSE(message.empty()) << r.body;
    EXPECT_NE(message.find(inMessage), std::string::npos) << r.body;
}

}  // namespace mcvr::test

// The ticket codec of signed URLs: what it signs, what it refuses, and its
// key files.
#include <gtest/gtest.h>

#include "core/util/error.h"
#include "server/catalogue/url_tickets.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr::server {
namespace {

using State = UrlTickets::Verdict::State;

const std::string kKey(32, 'k');
const std::string kCloud = UrlTickets::cloudSubject("0123456789abcdef0123456789abcdef");

TEST(UrlTickets, AnIssuedTicketIsValidUntilItsExpiryForItsSubjectAlone) {
    const UrlTickets tickets(kKey);
    const std::string id = tickets.tokenId("s3cret");
    const std::string t = tickets.issue(kCloud, 1000, id);
    const auto v = tickets.check(t, kCloud, 999);
    EXPECT_EQ(v.state, State::Valid);
    EXPECT_EQ(v.expiry, 1000);
    EXPECT_EQ(v.tokenId, id);
    EXPECT_EQ(tickets.check(t, kCloud, 1000).state, State::Expired);
    EXPECT_EQ(tickets.check(t, kCloud, 5000).state, State::Expired);
    EXPECT_EQ(tickets.check(t, UrlTickets::cloudSubject("ffff"), 999).state, State::Forged);
    EXPECT_EQ(tickets.check(t, UrlTickets::volumeSubject("engine"), 999).state, State::Forged);
}

TEST(UrlTickets, TicketsAreUrlSafeAndNeverHoldTheToken) {
    const UrlTickets tickets(kKey);
    const std::string t = tickets.issue(kCloud, 1790000000, tickets.tokenId("s3cret"));
    EXPECT_EQ(t.find("s3cret"), std::string::npos);
    for (char c : t)
        EXPECT_TRUE(std::isalnum((unsigned char)c) || c == '-' || c == '_' || c == '.') << t;
    EXPECT_EQ(tickets.tokenId("s3cret").size(), 16u);
    EXPECT_NE(tickets.tokenId("s3cret"), tickets.tokenId("s3cres"));
    // Keyed: another server's key gives other ids, so an id tells nothing offline.
    EXPECT_NE(UrlTickets(std::string(32, 'x')).tokenId("s3cret"), tickets.tokenId("s3cret"));
}

TEST(UrlTickets, EveryAlteredByteIsForged) {
    const UrlTickets tickets(kKey);
    const std::string t = tickets.issue(kCloud, 1000, tickets.tokenId("s3cret"));
    for (size_t i = 0; i < t.size(); ++i) {
        std::string bad = t;
        bad[i] = bad[i] == 'A' ? 'B' : 'A';
        EXPECT_EQ(tickets.check(bad, kCloud, 0).state, State::Forged) << bad;
    }
    // A later expiry, or another token's id, under the old MAC.
    const std::string mac = t.substr(t.rfind('.'));
    EXPECT_EQ(tickets.check("9999" + t.substr(t.find('.')), kCloud, 0).state, State::Forged);
    EXPECT_EQ(tickets.check("1000." + tickets.tokenId("other") + mac, kCloud, 0).state,
              State::Forged);
    for (const char* junk : {"", ".", "..", "1000", "1000.abc", "x.y.z", "1000..", "-1.a.b"})
        EXPECT_EQ(tickets.check(junk, kCloud, 0).state, State::Forged) << junk;
}

TEST(UrlTickets, AnotherKeyAcceptsNoTicket) {
    const UrlTickets a(kKey), b(std::string(40, 'z'));
    const std::string t = a.issue(kCloud, 1000, a.tokenId("s3cret"));
    EXPECT_EQ(b.check(t, kCloud, 0).state, State::Forged);
    const UrlTickets r1 = UrlTickets::withRandomKey(), r2 = UrlTickets::withRandomKey();
    EXPECT_EQ(r2.check(r1.issue(kCloud, 1000, "id"), kCloud, 0).state, State::Forged);
    EXPECT_EQ(r1.check(r1.issue(kCloud, 1000, "id"), kCloud, 0).state, State::Valid);
}

TEST(UrlTickets, KeyFilesAreTheirBytesAndShortOnesAreRefusedNamingTheFile) {
    test::TempDir dir;
    const auto key = dir.path() / "url.key";
    test::writeFile(key, std::string(32, 'q'));
    const UrlTickets fromFile = UrlTickets::fromKeyFile(key);
    const UrlTickets same(std::string(32, 'q'));
    EXPECT_EQ(fromFile.tokenId("t"), same.tokenId("t"));
    test::writeFile(key, std::string(31, 'q'));
    try {
        UrlTickets::fromKeyFile(key);
        FAIL() << "a 31-byte key was taken";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(key.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("31 bytes"), std::string::npos) << e.what();
    }
    EXPECT_THROW(UrlTickets::fromKeyFile(dir.path() / "absent.key"), Error);
    EXPECT_THROW(UrlTickets(std::string(8, 'k')), ArgumentError);
}

}  // namespace
}  // namespace mcvr::server

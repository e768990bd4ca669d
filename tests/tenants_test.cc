// TenantRegistry (server/tenants.h): the tokens file's lines, SHA-256, and
// authentication. Label: unit.
#include "tenants.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace hairsim {
namespace {

std::string Hex(const TenantRegistry::Digest& d) {
  std::string s;
  char b[3];
  for (uint8_t c : d) std::snprintf(b, sizeof b, "%02x", c), s += b;
  return s;
}

TEST(TenantsTest, Sha256OfAKnownInput) {
  EXPECT_EQ(Hex(TenantRegistry::Sha256("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(TenantsTest, EachBadLineIsNamed) {
  const std::string ok = Hex(TenantRegistry::Sha256("t"));
  std::vector<std::pair<TenantRegistry::Digest, Tenant>> out;
  std::string file = "# a comment\n\n";
  file += ok;
  file += " salon-a 3  # trailing\n";
  ASSERT_TRUE(TenantRegistry::Parse(file, &out).ok());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].second.name, "salon-a");
  EXPECT_EQ(out[0].second.quota, 3);
  for (const auto& [text, want] : std::vector<std::pair<std::string, std::string>>{
           {ok + " salon-a", "line 1: want"},
           {std::string(1, '\n').append(ok, 1).append(" salon-a 3"), "line 2: the token's SHA-256"},
           {ok + " Salon 3", "name"},
           {ok + " salon-a -1", "quota"},
           {ok + " salon-a 3 extra", "want"},
           {ok + " salon-a 3\n" + ok + " salon-a 4", "line 2: tenant salon-a twice"}}) {
    const Status s = TenantRegistry::Parse(text, &out);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(s.message().find(want), std::string::npos) << s.message();
  }
}

TEST(TenantsTest, TokensAuthenticateTheirTenantAndAFailedReloadKeepsTheTable) {
  const std::string path = ::testing::TempDir() + "/tokens";
  std::ofstream(path) << Hex(TenantRegistry::Sha256("secret-a")) << " salon-a 2\n"
                      << Hex(TenantRegistry::Sha256("secret-b")) << " salon-b 7\n";
  TenantRegistry r;
  ASSERT_TRUE(r.Load(path).ok());
  Tenant t;
  ASSERT_TRUE(r.Authenticate("secret-b", &t));
  EXPECT_EQ(t.name, "salon-b");
  EXPECT_EQ(t.quota, 7);
  EXPECT_FALSE(r.Authenticate("secret-", &t));
  EXPECT_FALSE(r.Authenticate("", &t));
  std::ofstream(path) << "broken\n";
  EXPECT_FALSE(r.Load(path).ok());
  EXPECT_TRUE(r.Authenticate("secret-a", &t));  // still in force
  EXPECT_EQ(r.size(), 2);
  EXPECT_NE(r.Load(path + ".missing").message().find("cannot read"), std::string::npos);
}

}  // namespace
}  // namespace hairsim

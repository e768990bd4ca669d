// The call log's lines (server/observer.h): JSON that parses whatever a
// client put in a name, and text lines that stay one line. Label: unit.
#include "observer.h"

#include <gtest/gtest.h>

namespace hairsim {
namespace {

TEST(ObserverTest, LinesCarryTheCallAndNoClientTextBreaksThem) {
  CallObserverFactory::Call c;
  c.method = "/hairsim.v1.HairSimulation/StepSession";
  c.session = "sessions/a\"b\\c\nd e";
  c.tenant = "salon-a";
  c.code = "OK";
  c.peer = "ipv4:127.0.0.1:4000";
  c.ms = 12.34;
  EXPECT_EQ(CallObserverFactory::Line(LogFormat::kJson, c),
            "{\"method\":\"/hairsim.v1.HairSimulation/StepSession\","
            "\"session\":\"sessions/a\\\"b\\\\c\\u000ad e\",\"tenant\":\"salon-a\","
            "\"code\":\"OK\",\"ms\":12.3,\"peer\":\"ipv4:127.0.0.1:4000\"}");
  const std::string text = CallObserverFactory::Line(LogFormat::kText, c);
  EXPECT_EQ(text,
            "call /hairsim.v1.HairSimulation/StepSession session=sessions/a\"b\\c?d?e "
            "tenant=salon-a code=OK ms=12.3 peer=ipv4:127.0.0.1:4000");
  c.session = c.tenant = "";
  EXPECT_NE(CallObserverFactory::Line(LogFormat::kText, c).find("session=- tenant=-"),
            std::string::npos);
}

TEST(ObserverTest, MetricsCountCallsByMethodAndCode) {
  Metrics m;
  m.Call("/x/A", "OK", 0.01, 100);
  m.Call("/x/A", "OK", 0.02, 50);
  m.Call("/x/A", "NOT_FOUND", 0.001, 10);
  double ok = -1, not_found = -1, bytes = -1;
  for (const auto& family : m.registry()->Collect())
    for (const auto& metric : family.metric) {
      std::string code;
      for (const auto& l : metric.label)
        if (l.name == "code") code = l.value;
      if (family.name == "hairsim_calls_total")
        (code == "OK" ? ok : not_found) = metric.counter.value;
      if (family.name == "hairsim_sent_bytes_total") bytes = metric.counter.value;
    }
  EXPECT_EQ(ok, 2);
  EXPECT_EQ(not_found, 1);
  EXPECT_EQ(bytes, 160);
}

}  // namespace
}  // namespace hairsim

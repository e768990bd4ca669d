// MemoryBudget (server/memory_budget.h): reservations never take the
// budget past its limit and always give back what they hold. Label: unit.
#include "memory_budget.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace hairsim {
namespace {

TEST(MemoryBudgetTest, ReservationsStayWithinTheLimitAndGiveBack) {
  MemoryBudget budget(1000);
  MemoryBudget::Reservation a, b;
  ASSERT_TRUE(budget.Reserve(600, &a));
  EXPECT_FALSE(budget.Reserve(500, &b));  // would be 1100
  EXPECT_EQ(b.bytes(), 0);
  ASSERT_TRUE(budget.Reserve(400, &b));
  EXPECT_EQ(budget.used(), 1000);
  EXPECT_FALSE(a.Resize(601));  // a growth that does not fit changes nothing
  EXPECT_EQ(a.bytes(), 600);
  EXPECT_TRUE(a.Resize(100));  // shrinking always fits
  EXPECT_TRUE(b.Resize(900));
  EXPECT_EQ(budget.used(), 1000);
  {
    MemoryBudget::Reservation moved = std::move(a);
    EXPECT_EQ(a.bytes(), 0);
    EXPECT_EQ(moved.bytes(), 100);
  }
  EXPECT_EQ(budget.used(), 900);
  b.Release();
  EXPECT_EQ(budget.used(), 0);
  EXPECT_FALSE(budget.Reserve(-1, &a));
}

TEST(MemoryBudgetTest, ConcurrentReservationsNeverExceedIt) {
  MemoryBudget budget(10'000);
  std::vector<std::thread> threads;
  std::atomic<int64_t> peak{0};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 20'000; ++i) {
        MemoryBudget::Reservation r;
        if (budget.Reserve(1 + i % 3000, &r)) {
          const int64_t used = budget.used();
          int64_t p = peak.load();
          while (used > p && !peak.compare_exchange_weak(p, used)) {
          }
          r.Resize(i % 5000);
        }
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_LE(peak.load(), 10'000);
  EXPECT_EQ(budget.used(), 0);
}

}  // namespace
}  // namespace hairsim

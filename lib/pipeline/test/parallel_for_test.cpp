#include "pipeline/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

namespace ridesense::pipeline {
namespace {

TEST(ParallelForEach, EveryItemOnceIntoItsSlotForAnyThreadCount) {
  for (int jobs : {1, 2, 3, 8, 100}) {
    std::vector<int> slots(37, 0);
    std::atomic<int> calls{0};
    parallel_for_each(slots.size(), jobs, [&](std::size_t k) {
      slots[k] += static_cast<int>(k) * 2 + 1;
      ++calls;
    });
    EXPECT_EQ(calls.load(), 37) << jobs;
    for (std::size_t k = 0; k < slots.size(); ++k) EXPECT_EQ(slots[k], static_cast<int>(k) * 2 + 1) << jobs;
  }
  parallel_for_each(0, 4, [](std::size_t) { ADD_FAILURE() << "no items, no call"; });
}

TEST(ParallelForEach, TheErrorOfTheLowestFailingItemIsRethrownAndTheItemsBelowItAllRun) {
  for (int jobs : {1, 2, 4}) {
    std::vector<int> ran(50, 0);
    try {
      parallel_for_each(ran.size(), jobs, [&](std::size_t k) {
        ran[k] = 1;
        if (k == 31 || k == 17 || k == 40) throw std::invalid_argument("item " + std::to_string(k));
      });
      ADD_FAILURE() << "no error with " << jobs << " jobs";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "item 17") << jobs;
    }
    for (std::size_t k = 0; k <= 17; ++k) EXPECT_EQ(ran[k], 1) << k << ", " << jobs << " jobs";
  }
}

}  // namespace
}  // namespace ridesense::pipeline

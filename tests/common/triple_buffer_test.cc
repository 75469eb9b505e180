// TripleBuffer: the plan handover between planner and 400 Hz loop.
#include "common/triple_buffer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace stride::common {
namespace {

struct Pair {
  long a = 0, b = 0;  // b == 2 a when consistent
};

TEST(TripleBuffer, ReaderGetsTheNewestValueOnce) {
  TripleBuffer<int> buffer;
  EXPECT_FALSE(buffer.Acquire());
  buffer.back() = 1;
  buffer.Publish();
  buffer.back() = 2;
  buffer.Publish();
  EXPECT_TRUE(buffer.Acquire());
  EXPECT_EQ(buffer.front(), 2);
  EXPECT_FALSE(buffer.Acquire());
  EXPECT_EQ(buffer.front(), 2);
  buffer.back() = 3;
  EXPECT_EQ(buffer.front(), 2) << "the writer's slot is not the reader's";
  buffer.Publish();
  EXPECT_TRUE(buffer.Acquire());
  EXPECT_EQ(buffer.front(), 3);
}

TEST(TripleBuffer, WriterNeverTouchesTheReadersSlot) {
  TripleBuffer<int> buffer;
  for (int i = 0; i < 100; ++i) {
    buffer.back() = i;
    buffer.Publish();
    if (i % 3 == 0) {
      ASSERT_TRUE(buffer.Acquire());
      ASSERT_EQ(buffer.front(), i);
      ASSERT_NE(&buffer.back(), &buffer.front());
    }
  }
}

TEST(TripleBuffer, ConcurrentHandoverIsNeverTorn) {
  TripleBuffer<Pair> buffer;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long n = 1; n <= 200000; ++n) {
      Pair& p = buffer.back();
      p.a = n;
      p.b = 2 * n;
      buffer.Publish();
    }
    done = true;
  });
  long last = 0, received = 0;
  while (true) {
    const bool finished = done.load();
    if (buffer.Acquire()) {
      const Pair& p = buffer.front();
      ASSERT_EQ(p.b, 2 * p.a);
      ASSERT_GT(p.a, last) << "values arrive in order";
      last = p.a;
      ++received;
    } else if (finished) {
      break;
    }
  }
  writer.join();
  EXPECT_GT(received, 0);
  EXPECT_EQ(last, 200000) << "the last value is always delivered";
}

}  // namespace
}  // namespace stride::common

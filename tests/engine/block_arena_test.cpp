// Block::operator new / delete: the block arena (engine/src/block.cpp). Blocks made one after
// another lie next to each other; any alignment up to 4096 is honoured; large blocks, throwing
// constructors and threads are served.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "blockflow/block.h"

// Under AddressSanitizer (GCC says so with __SANITIZE_ADDRESS__, clang with __has_feature) the
// arena is off, as in engine/src/block.cpp.
#if defined(__SANITIZE_ADDRESS__)
#define BLOCKFLOW_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BLOCKFLOW_TEST_ASAN 1
#endif
#endif
#ifndef BLOCKFLOW_TEST_ASAN
#define BLOCKFLOW_TEST_ASAN 0
#endif

namespace blockflow {
namespace {

// The size of the gain block: a vtable pointer, the Block's declarations and one double.
class Small final : public Block {
 public:
  explicit Small(double v = 0.0) : value(v) {}
  void output(const BlockContext&) const override {}
  double value;
};

template <std::size_t kAlign>
class Aligned final : public Block {
 public:
  void output(const BlockContext&) const override {}
  alignas(kAlign) std::array<double, 4> values{};
};

class Large final : public Block {
 public:
  void output(const BlockContext&) const override {}
  std::array<double, 20'000> values{};  // 160 kB, more than a chunk
};

class Throws final : public Block {
 public:
  Throws() { throw std::runtime_error("bad parameter"); }
  void output(const BlockContext&) const override {}
};

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

TEST(BlockArena, BlocksMadeOneAfterAnotherLieNextToEachOther) {
#if BLOCKFLOW_TEST_ASAN
  GTEST_SKIP() << "under AddressSanitizer blocks come from the general heap, so that it checks them";
#endif
  // Each constructor allocates its declarations in between; the blocks are still adjacent:
  // sizeof(Small) = 24 rounded up to the 16-byte default alignment, 32 bytes apart, except
  // where the 64 kB chunk runs out (at most once for 3.2 kB of blocks).
  ASSERT_EQ(sizeof(Small), 24u);
  std::vector<std::unique_ptr<Small>> blocks;
  for (int i = 0; i < 100; ++i) blocks.push_back(std::make_unique<Small>(i));
  int apart = 0;
  for (std::size_t i = 1; i < blocks.size(); ++i)
    if (address(blocks[i].get()) - address(blocks[i - 1].get()) != 32) ++apart;
  EXPECT_LE(apart, 1);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(blocks[i]->value, i);
}

TEST(BlockArena, AnyAlignmentUpTo4096IsHonoured) {
  auto a16 = std::make_unique<Aligned<16>>();
  auto a64 = std::make_unique<Aligned<64>>();
  auto small = std::make_unique<Small>();  // between the aligned ones, so that they must skip
  auto a4096 = std::make_unique<Aligned<4096>>();
  auto a128 = std::make_unique<Aligned<128>>();
  EXPECT_EQ(address(&a16->values) % 16, 0u);
  EXPECT_EQ(address(&a64->values) % 64, 0u);
  EXPECT_EQ(address(&a4096->values) % 4096, 0u);
  EXPECT_EQ(address(&a128->values) % 128, 0u);
  a4096->values[3] = 1.5;
  a128->values[0] = 2.5;
  EXPECT_EQ(a4096->values[3] + a128->values[0] + small->value, 4.0);
}

TEST(BlockArena, ABlockLargerThanAChunkIsServedAndFreed) {
  for (int round = 0; round < 50; ++round) {  // 8 MB in all: freed, or the test still passes but leaks
    auto big = std::make_unique<Large>();
    auto after = std::make_unique<Small>(1.0);
    big->values.back() = static_cast<double>(round);
    EXPECT_EQ(big->values.front(), 0.0);
    EXPECT_EQ(big->values.back(), round);
    EXPECT_EQ(after->value, 1.0);
    // The small block does not sit inside the large one.
    EXPECT_FALSE(address(after.get()) >= address(big.get()) && address(after.get()) < address(big.get() + 1));
  }
}

TEST(BlockArena, AThrowingConstructorGivesItsMemoryBackAndTheArenaGoesOn) {
  for (int i = 0; i < 1000; ++i) EXPECT_THROW((void)std::make_unique<Throws>(), std::runtime_error);
  auto a = std::make_unique<Small>(3.0);
  auto b = std::make_unique<Small>(4.0);
  EXPECT_EQ(a->value + b->value, 7.0);
}

// A block type with its own operator new but none of its own delete (a mistake C++ allows):
// its memory reaches the arena's delete, which hands what it did not allocate to the global one.
class OwnNew final : public Block {
 public:
  static void* operator new(std::size_t n) { return ::operator new(n); }
  void output(const BlockContext&) const override {}
  double value = 6.0;
};

// GCC sees the mismatch this test is about, and warns of it.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
TEST(BlockArena, MemoryItDidNotHandOutGoesToTheGlobalDelete) {
  for (int i = 0; i < 1000; ++i) {
    std::unique_ptr<Block> b(new OwnNew());
    EXPECT_EQ(static_cast<OwnNew*>(b.get())->value, 6.0);
  }
  auto s = std::make_unique<Small>(1.0);  // the arena still works
  EXPECT_EQ(s->value, 1.0);
}
#pragma GCC diagnostic pop

TEST(BlockArena, NothrowNewWorks) {
  std::unique_ptr<Small> s(new (std::nothrow) Small(2.0));
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->value, 2.0);
  std::unique_ptr<Aligned<64>> a(new (std::nothrow) Aligned<64>());
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(address(&a->values) % 64, 0u);
}

TEST(BlockArena, PlacementNewStillWorks) {
  alignas(Small) unsigned char storage[sizeof(Small)];
  Small* s = new (storage) Small(5.0);
  EXPECT_EQ(address(s), address(storage));
  EXPECT_EQ(s->value, 5.0);
  s->~Small();
}

TEST(BlockArena, ThreadsMakingAndFreeingBlocksDoNotShareMemory) {
  // Two threads make, check and free blocks at once; every block keeps the value it was given
  // (two blocks handed the same memory would overwrite each other's).
  const auto work = [](double tag, bool& ok) {
    ok = true;
    for (int round = 0; round < 20; ++round) {
      std::vector<std::unique_ptr<Small>> blocks;
      for (int i = 0; i < 2000; ++i) blocks.push_back(std::make_unique<Small>(tag + i));
      for (int i = 0; i < 2000; ++i) ok = ok && blocks[i]->value == tag + i;
    }
  };
  bool ok1 = false, ok2 = false;
  std::thread t1(work, 0.0, std::ref(ok1)), t2(work, 1e6, std::ref(ok2));
  t1.join();
  t2.join();
  EXPECT_TRUE(ok1);
  EXPECT_TRUE(ok2);
}

}  // namespace
}  // namespace blockflow

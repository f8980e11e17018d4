// The cores' mailbox (hal/include/momenta/hal/spsc_mailbox.h) on the host:
// sequence numbers and latest-value semantics, a torn read forced deterministically (a
// publish from inside the read), and two threads hammering it: every message the reader
// accepts must be one the writer wrote, whole (each word is a function of the message
// number and the word index, so a mix of two messages cannot pass), with increasing numbers.
#include "momenta/hal/spsc_mailbox.h"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <thread>

#include <CppUTest/TestHarness.h>

using namespace momenta::platform;

namespace {

constexpr std::size_t kWords = 32;  // 128 bytes, about a report of the 7-DOF cycle

struct Message {
  std::uint32_t number;
  std::uint32_t word[kWords - 1];
};

// Word i of message n: distinct for every (n, i), so any mix of two messages is visible.
std::uint32_t pattern(std::uint32_t n, std::size_t i) {
  return n * 2654435761u + static_cast<std::uint32_t>(i) * 40503u + 1u;
}

Message make(std::uint32_t n) {
  Message m{};
  m.number = n;
  for (std::size_t i = 0; i + 1 < kWords; ++i) m.word[i] = pattern(n, i);
  return m;
}

bool whole(const Message& m) {
  for (std::size_t i = 0; i + 1 < kWords; ++i) {
    if (m.word[i] != pattern(m.number, i)) return false;
  }
  return true;
}

int as_int(MailboxRead r) { return static_cast<int>(r); }

// Publishes a message from inside the reader's copy, at word `at`, on the first `times` reads.
struct PublishDuringRead {
  SpscMailbox<Message, PublishDuringRead>* box = nullptr;
  std::uint32_t next = 0;
  int times = 0;
  std::size_t at = 5;
  void operator()(std::size_t word) {
    if (box != nullptr && times > 0 && word == at) {
      --times;
      box->publish(make(next++));
    }
  }
};

}  // namespace

TEST_GROUP(SpscMailbox){};

TEST(SpscMailbox, DeliversTheNewestWholeMessageAndCountsTheMissedOnes) {
  SpscMailbox<Message> box;
  Message out = make(999);
  std::uint32_t number = 0;
  CHECK_EQUAL(as_int(MailboxRead::kNoNew), as_int(box.read(out, number)));
  CHECK_EQUAL(999u, out.number);  // untouched
  CHECK_EQUAL(1u, box.publish(make(10)));
  CHECK_EQUAL(as_int(MailboxRead::kNew), as_int(box.read(out, number)));
  CHECK_EQUAL(1u, number);
  CHECK_EQUAL(10u, out.number);
  CHECK_TRUE(whole(out));
  CHECK_EQUAL(as_int(MailboxRead::kNoNew), as_int(box.read(out, number)));
  box.publish(make(11));
  box.publish(make(12));
  CHECK_EQUAL(4u, box.publish(make(13)));
  CHECK_EQUAL(as_int(MailboxRead::kNew), as_int(box.read(out, number)));
  CHECK_EQUAL(4u, number);
  CHECK_EQUAL(13u, out.number);  // latest value
  CHECK_EQUAL(2u, box.missed());  // 11 and 12 were overwritten unread
  CHECK_EQUAL(0u, box.torn_reads());
  CHECK_EQUAL(4u, box.published());
}

TEST(SpscMailbox, FirstReadCountsTheMessagesBeforeIt) {
  SpscMailbox<Message> box;
  for (std::uint32_t n = 0; n < 5; ++n) box.publish(make(n));
  Message out{};
  std::uint32_t number = 0;
  CHECK_EQUAL(as_int(MailboxRead::kNew), as_int(box.read(out, number)));
  CHECK_EQUAL(5u, number);
  CHECK_EQUAL(4u, out.number);
  CHECK_EQUAL(4u, box.missed());
}

TEST(SpscMailbox, AReadOverlappingAWriteIsRetriedNeverDeliveredTorn) {
  SpscMailbox<Message, PublishDuringRead> box;
  box.publish(make(1));
  box.hook().box = &box;
  box.hook().next = 2;
  box.hook().times = 1;  // the first attempt sees message 1's first words, then message 2 lands
  Message out{};
  std::uint32_t number = 0;
  CHECK_EQUAL(as_int(MailboxRead::kNew), as_int(box.read(out, number)));
  CHECK_EQUAL(1u, box.torn_reads());
  CHECK_EQUAL(2u, number);
  CHECK_EQUAL(2u, out.number);  // the retry got the new message, whole
  CHECK_TRUE(whole(out));
}

TEST(SpscMailbox, AWriterInsideEveryAttemptGivesTornAndLeavesTheOutputAlone) {
  SpscMailbox<Message, PublishDuringRead> box;
  box.publish(make(1));
  box.hook().box = &box;
  box.hook().next = 2;
  box.hook().times = 3;
  Message out = make(77);
  std::uint32_t number = 0;
  CHECK_EQUAL(as_int(MailboxRead::kTorn), as_int(box.read(out, number, 3)));
  CHECK_EQUAL(3u, box.torn_reads());
  CHECK_EQUAL(77u, out.number);
  CHECK_TRUE(whole(out));
  // The writer has left: the next read gets its last message (4) whole.
  CHECK_EQUAL(as_int(MailboxRead::kNew), as_int(box.read(out, number)));
  CHECK_EQUAL(4u, out.number);
  CHECK_EQUAL(4u, number);
}

TEST(SpscMailbox, TwoThreadsNeverSeeATornOrStaleMessage) {
  SpscMailbox<Message> box;
  // The writer publishes until the reader has accepted kWanted messages (or kCap were
  // written): on a loaded machine the threads run concurrently only part of the time, and
  // this keeps the test going until many reads, torn or not, have happened.
  constexpr std::uint32_t kWanted = 2000, kCap = 2000000;
  std::atomic<bool> go{false}, enough{false};
  std::atomic<std::uint32_t> written{0};
  std::thread writer([&] {
    while (!go.load(std::memory_order_acquire)) {
    }
    std::uint32_t n = 1;
    for (; n <= kCap && !enough.load(std::memory_order_relaxed); ++n) {
      box.publish(make(n));
      for (volatile int spin = 0; spin < 300; spin = spin + 1) {  // a pause, so reads also succeed
      }
    }
    written.store(n - 1, std::memory_order_release);
  });
  std::uint32_t accepted = 0, broken = 0, out_of_order = 0, wrong_number = 0, last = 0;
  go.store(true, std::memory_order_release);
  for (;;) {
    Message out{};
    std::uint32_t number = 0;
    const MailboxRead got = box.read(out, number);
    if (got == MailboxRead::kNew) {
      ++accepted;
      if (!whole(out)) ++broken;
      if (out.number <= last) ++out_of_order;
      if (number != out.number) ++wrong_number;  // message n is the writer's n-th publish
      last = out.number;
      if (accepted == kWanted) enough.store(true, std::memory_order_relaxed);
    }
    const std::uint32_t w = written.load(std::memory_order_acquire);
    if (w != 0 && last == w) break;  // the writer is done and its last message was read
  }
  writer.join();
  CHECK_EQUAL(0u, broken);
  CHECK_EQUAL(0u, out_of_order);
  CHECK_EQUAL(0u, wrong_number);
  // Every message up to the last one read was either read or counted as missed.
  CHECK_EQUAL(last, accepted + box.missed());
  std::printf("\ntwo threads: %u written, %u read, %u overwritten unread, %u torn reads retried\n",
              static_cast<unsigned>(last), static_cast<unsigned>(accepted), static_cast<unsigned>(box.missed()),
              static_cast<unsigned>(box.torn_reads()));
}

// Momenta HAL — single-producer / single-consumer mailbox for fixed-size messages between
// two cores (or threads) that share memory: a sequence lock (Lamport 1977, "Concurrent
// reading and writing"; the Linux seqcount), lock-free and allocation-free.
//
// Latest-value semantics: the consumer always gets the newest complete message; a message
// overwritten before it was read is counted as missed (the sequence numbers tell how many),
// never delivered torn. The producer never waits for the consumer (a stalled consumer cannot
// stall the producer, which is what a supervisor pair needs: each side detects a stall of the
// other from the sequence numbers not moving).
//
// Protocol (one writer, one reader; seq_ is even when the payload is stable):
//   writer: seq_ = s + 1 (odd: write in progress); release fence; payload words (relaxed);
//           seq_ = s + 2 (release store).
//   reader: s1 = seq_ (acquire); s1 odd -> busy; payload words (relaxed); acquire fence;
//           s2 = seq_ (relaxed); s1 != s2 -> torn (the writer was inside); else the copy is
//           the complete message number s1 / 2.
// The release fence after the odd store orders it before the payload stores; the acquire
// fence before the re-read orders the payload loads before it (C++17 [atomics.fences]).
// Code GCC 12 emits for the Cortex-M33 (Armv8-M Mainline, checked in the disassembly of
// the dual-core image): both fences `dmb ish` (ISH: the shareability domain of both cores),
// the acquire load of seq_ LDA and the release store STL (Armv8-M's load-acquire /
// store-release); on Armv7-M the latter two become LDR + DMB and DMB + STR. The payload
// accesses are plain LDR/STR, ordered only by those barriers, which is all a seqlock needs.
// The payload is moved as 32-bit relaxed atomics, so the racing reads are not undefined
// behaviour in C++ and are single-copy atomic per word on the target.
//
// Message requirements: trivially copyable, a multiple of 4 bytes (static_assert).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace momenta {
namespace platform {

enum class MailboxRead : std::uint8_t {
  kNew = 0,      // a complete message newer than the last one read
  kNoNew = 1,    // nothing published since the last read (or ever)
  kTorn = 2,     // every attempt overlapped a write: no message this time (try again later)
};

// Called by read() between copying payload words; the default does nothing. Tests use it
// to publish in the middle of a read (a deterministic torn read).
struct NoReadHook {
  void operator()(std::size_t /*word*/) const {}
};

template <class Message, class ReadHook = NoReadHook>
class SpscMailbox {
  static_assert(std::is_trivially_copyable<Message>::value, "mailbox messages are copied word by word");
  static_assert(sizeof(Message) % 4u == 0u, "mailbox messages are a whole number of 32-bit words");
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "the mailbox needs lock-free 32-bit atomics");

 public:
  static constexpr std::size_t kWords = sizeof(Message) / 4u;

  // ---- producer side (one core / thread only) ----
  // Never blocks. Returns the message number (1, 2, ...) it published.
  std::uint32_t publish(const Message& message) {
    std::uint32_t words[kWords];
    std::memcpy(words, &message, sizeof words);
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1u, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) payload_[i].store(words[i], std::memory_order_relaxed);
    seq_.store(s + 2u, std::memory_order_release);
    return (s + 2u) / 2u;
  }

  // ---- consumer side (one core / thread only) ----
  // Copies the newest complete message into `out` (kNew) and, through `number`, its
  // message number; kNoNew leaves `out` untouched; kTorn after `attempts` reads that all
  // overlapped a write (`out` untouched, counted in torn_reads()).
  MailboxRead read(Message& out, std::uint32_t& number, int attempts = 4) {
    for (int a = 0; a < attempts; ++a) {
      const std::uint32_t s1 = seq_.load(std::memory_order_acquire);
      if (s1 == last_seq_) return MailboxRead::kNoNew;
      if ((s1 & 1u) != 0u) {
        ++torn_;
        continue;
      }
      std::uint32_t words[kWords];
      for (std::size_t i = 0; i < kWords; ++i) {
        hook_(i);
        words[i] = payload_[i].load(std::memory_order_relaxed);
      }
      std::atomic_thread_fence(std::memory_order_acquire);
      const std::uint32_t s2 = seq_.load(std::memory_order_relaxed);
      if (s1 != s2) {
        ++torn_;
        continue;
      }
      // Messages published since the last one read and never seen (latest-value semantics).
      // (last_seq_ starts at kNever = 0, so the first read counts the messages before it.)
      missed_ += (s1 - last_seq_) / 2u - 1u;
      last_seq_ = s1;
      std::memcpy(&out, words, sizeof words);
      number = s1 / 2u;
      return MailboxRead::kNew;
    }
    return MailboxRead::kTorn;
  }

  // Consumer-side statistics: reads that overlapped a write (each retried), and messages
  // overwritten before they could be read.
  std::uint32_t torn_reads() const { return torn_; }
  std::uint32_t missed() const { return missed_; }
  // Either side: messages published so far (a stalled producer's count stops moving).
  std::uint32_t published() const { return seq_.load(std::memory_order_acquire) / 2u; }

  ReadHook& hook() { return hook_; }

 private:
  static constexpr std::uint32_t kNever = 0u;  // seq_ before the first publish
  // Shared: written by the producer only.
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<std::uint32_t> payload_[kWords] = {};
  // Consumer-only state.
  std::uint32_t last_seq_ = kNever;
  std::uint32_t torn_ = 0;
  std::uint32_t missed_ = 0;
  ReadHook hook_{};
};

}  // namespace platform
}  // namespace momenta

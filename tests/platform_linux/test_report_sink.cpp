// RingReportSink: bounded, FIFO, and every refused report is counted.
#include "momenta/hal/report_sink.h"

#include <atomic>
#include <cstring>
#include <thread>

#include <CppUTest/TestHarness.h>

using namespace momenta::platform;

TEST_GROUP(RingReportSink){};

TEST(RingReportSink, KeepsOrderAndCountsWhatDoesNotFit) {
  RingReportSink<8> sink;
  ReportSink& as_hal = sink;
  for (int i = 0; i < 11; ++i) {
    const bool accepted = as_hal.submit(make_report(i, Severity::kInfo, 0, "event", i));
    CHECK_EQUAL(i < 8, accepted);
  }
  CHECK_EQUAL(3u, as_hal.dropped());
  CHECK_EQUAL(8u, sink.size());
  Report r;
  for (int i = 0; i < 8; ++i) {
    CHECK_TRUE(sink.pop(r));
    CHECK_EQUAL(i, r.value);  // the oldest kept, the newest refused
  }
  CHECK_FALSE(sink.pop(r));
  CHECK_TRUE(sink.submit(make_report(0, Severity::kFault, 1u << 16, "after drain")));
  CHECK_EQUAL(3u, sink.dropped());  // drops are never forgotten
}

TEST(RingReportSink, TextIsTruncatedNeverOverrun) {
  char longer[200];
  std::memset(longer, 'x', sizeof longer - 1);
  longer[sizeof longer - 1] = '\0';
  const Report r = make_report(1, Severity::kWarning, 2, longer, 3);
  CHECK_EQUAL(Report::kMaxText - 1, std::strlen(r.text));
  CHECK_EQUAL('\0', make_report(0, Severity::kInfo, 0, nullptr).text[0]);
  STRCMP_EQUAL("bus-off", make_report(0, Severity::kFault, 0, "bus-off").text);
}

TEST(RingReportSink, ProducerAndConsumerThreadsAccountForEveryReport) {
  static RingReportSink<64> sink;  // static: big, and outlives the threads
  const int n = 200000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (int i = 0; i < n; ++i) sink.submit(make_report(i, Severity::kInfo, 0, "x", i));
    done.store(true);
  });
  long received = 0;
  long last = -1;
  bool ordered = true;
  Report r;
  for (;;) {  // ends when the producer is done and the ring is empty: cannot hang
    const bool finished = done.load();  // read BEFORE the last pop
    if (sink.pop(r)) {
      if (r.value <= last) ordered = false;
      last = static_cast<long>(r.value);
      ++received;
    } else if (finished) {
      break;
    }
  }
  producer.join();
  CHECK_TRUE(ordered);
  CHECK_EQUAL(n, received + static_cast<long>(sink.dropped()));
}

// The C++ codec and protocol/momenta.dbc say the same thing, checked through the
// generic DBC reader (tools/dbc, separate bit-walking code written from the DBC definition):
//   - every catalogue message is in the DBC with the codec's id, length and CAN/CAN FD kind,
//     and the DBC has no message and no signal the codec does not know;
//   - every signal has the same start bit, width, byte order, signedness, scale, offset, range;
//   - frames encoded by the C++ codec decode with the DBC to the same values, and frames built
//     signal by signal with the DBC decode with the C++ codec to the same values.
#include "catalogue_cases.h"

#include <momenta/dbc/dbc.h>
#include <momenta/reaction/strategies.h>

#include <cstring>
#include <random>
#include <set>

#include <CppUTest/TestHarness.h>

using namespace catalogue_test;
using momenta::platform::CanFrame;

namespace {

momenta::dbc::Database load_or_fail() {
  try {
    return momenta::dbc::load_dbc(MOMENTA_CAN_DBC);
  } catch (const momenta::dbc::DbcError& e) {
    FAIL(e.what());
  }
  return {};
}

// Loaded per test (a static would count as a leak for CppUTest's detector).
template <class M>
const momenta::dbc::Message& dbc_message(const momenta::dbc::Database& db, const MessageCase<M>& c) {
  const momenta::dbc::Message* m = db.find(c.dbc_name);
  CHECK_TEXT(m != nullptr, ("DBC has no message " + c.dbc_name).c_str());
  return *m;
}

struct SameLayout {
  const momenta::dbc::Database& db;
  std::set<std::string>* seen;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    const momenta::dbc::Message& dm = dbc_message(db, c);
    seen->insert(c.dbc_name);
    std::mt19937_64 rng(1);
    CanFrame f;
    CHECK(momenta::can::encode(random_message(c, rng), f).ok());
    CHECK_EQUAL_TEXT(dm.id, f.id, (c.dbc_name + ": id").c_str());
    CHECK_EQUAL_TEXT(dm.extended, f.extended, (c.dbc_name + ": id width").c_str());
    CHECK_EQUAL_TEXT(dm.size, static_cast<int>(f.length), (c.dbc_name + ": length").c_str());
    CHECK_EQUAL_TEXT(dm.fd, f.fd, (c.dbc_name + ": CAN FD flag (VFrameFormat)").c_str());
    CHECK_EQUAL_TEXT(dm.signals.size(), c.fields.size(), (c.dbc_name + ": signal count").c_str());
    for (const Field<M>& fld : c.fields) {
      const std::string where = c.dbc_name + "." + fld.dbc_name;
      const momenta::dbc::Signal* s = dm.signal(fld.dbc_name);
      CHECK_TEXT(s != nullptr, ("DBC lacks " + where).c_str());
      CHECK_EQUAL_TEXT(static_cast<int>(fld.spec.start), s->start_bit, (where + ": start bit").c_str());
      CHECK_EQUAL_TEXT(static_cast<int>(fld.spec.bits), s->length, (where + ": length").c_str());
      CHECK_TEXT(s->little_endian, (where + ": byte order").c_str());
      CHECK_EQUAL_TEXT(fld.spec.is_signed, s->is_signed, (where + ": signedness").c_str());
      DOUBLES_EQUAL_TEXT(fld.spec.scale, s->factor, 1e-15 * fld.spec.scale, (where + ": scale").c_str());
      DOUBLES_EQUAL_TEXT(fld.spec.offset, s->offset, 0.0, (where + ": offset").c_str());
      const double tol = 1e-9 * fld.spec.scale;
      DOUBLES_EQUAL_TEXT(fld.spec.physical_min(), s->minimum, tol, (where + ": minimum").c_str());
      DOUBLES_EQUAL_TEXT(fld.spec.physical_max(), s->maximum, tol, (where + ": maximum").c_str());
      CHECK_TEXT(!s->comment.empty(), (where + ": no CM_ comment").c_str());
      STRCMP_EQUAL_TEXT(fld.spec.unit, s->unit.c_str(), (where + ": unit").c_str());
    }
  }
};

struct CppToDbc {
  const momenta::dbc::Database& db;
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    const momenta::dbc::Message& dm = dbc_message(db, c);
    std::mt19937_64 rng(1234);
    for (int trial = 0; trial < 100; ++trial) {
      M m = random_message(c, rng);
      for (const Field<M>& fld : c.fields) {
        if (!fld.coupled && fld.spec.scale != 1.0) fld.set(m, random_in_range(fld.spec, rng));
      }
      CanFrame f;
      CHECK(momenta::can::encode(m, f).ok());
      for (const Field<M>& fld : c.fields) {
        const momenta::dbc::Signal* s = dm.signal(fld.dbc_name);
        double dbc_value = 0.0;
        try {
          dbc_value = momenta::dbc::decode_signal(*s, f.data, f.length);
        } catch (const momenta::dbc::DbcError& e) {
          FAIL((c.dbc_name + "." + fld.dbc_name + ": " + e.what()).c_str());
        }
        const double tolerance = fld.spec.scale == 1.0 ? 0.0 : 0.5 * fld.spec.scale * (1.0 + 1e-9);
        DOUBLES_EQUAL_TEXT(fld.get(m), dbc_value, tolerance, (c.dbc_name + "." + fld.dbc_name).c_str());
        ++*checked;
      }
    }
  }
};

struct DbcToCpp {
  const momenta::dbc::Database& db;
  int* checked;
  template <class M>
  void operator()(const MessageCase<M>& c) {
    const momenta::dbc::Message& dm = dbc_message(db, c);
    std::mt19937_64 rng(4321);
    for (int trial = 0; trial < 100; ++trial) {
      const M expected = random_message(c, rng);  // consistent values on the grid
      CanFrame f;
      CHECK(momenta::can::encode(expected, f).ok());  // only for the id and length
      std::memset(f.data, 0, sizeof f.data);
      for (const Field<M>& fld : c.fields) {
        try {
          momenta::dbc::encode_signal(*dm.signal(fld.dbc_name), fld.get(expected), f.data, dm.size);
        } catch (const momenta::dbc::DbcError& e) {
          FAIL((c.dbc_name + "." + fld.dbc_name + ": " + e.what()).c_str());
        }
      }
      M decoded;
      const auto r = momenta::can::decode(f, decoded);
      CHECK_TEXT(r.ok(), (c.dbc_name + ": C++ rejects the DBC-built frame: " + r.reason).c_str());
      for (const Field<M>& fld : c.fields) {
        DOUBLES_EQUAL_TEXT(fld.get(expected), fld.get(decoded), 1e-9 * fld.spec.scale,
                           (c.dbc_name + "." + fld.dbc_name).c_str());
        ++*checked;
      }
    }
  }
};

}  // namespace

TEST_GROUP(CatalogueVsDbc) {
  momenta::dbc::Database db;
  void setup() override { db = load_or_fail(); }
  void teardown() override { db = momenta::dbc::Database{}; }
};

TEST(CatalogueVsDbc, EveryMessageAndSignalHasTheSameLayout) {
  std::set<std::string> seen;
  for_each_case(SameLayout{db, &seen});
  for (const momenta::dbc::Message& m : db.messages) {
    CHECK_TEXT(seen.count(m.name) == 1, ("DBC message " + m.name + " is not in the C++ catalogue").c_str());
  }
  CHECK_EQUAL(28u, seen.size());  // 8 JointState + 8 JointCommand + 12 others: ids 0x100..0x11B
}

TEST(CatalogueVsDbc, FramesEncodedInCppDecodeWithTheDbc) {
  int checked = 0;
  for_each_case(CppToDbc{db, &checked});
  CHECK(checked > 10000);
}

TEST(CatalogueVsDbc, FramesBuiltWithTheDbcDecodeInCpp) {
  int checked = 0;
  for_each_case(DbcToCpp{db, &checked});
  CHECK(checked > 10000);
}

TEST(CatalogueVsDbc, EnumValueNamesCoverTheCodesOfTheCatalogue) {
  const momenta::dbc::Message* e = db.find("CollisionEvent");
  CHECK(e != nullptr);
  const momenta::dbc::Signal* level = e->signal("level");
  CHECK_EQUAL(3u, level->value_names.size());
  STRCMP_EQUAL("collision", level->value_names.at(static_cast<int>(momenta::can::EventLevel::kCollision)).c_str());
  CHECK_EQUAL(static_cast<std::size_t>(momenta::can::kMaxReactionCode) + 1u, e->signal("reaction")->value_names.size());
  // The wire codes are core's Strategy values: every strategy core can choose has its code and
  // its name in the DBC's value tables (CollisionEvent and Status), and nothing beyond them.
  CHECK_EQUAL(momenta::kStrategyCount, static_cast<int>(momenta::can::kMaxReactionCode) + 1);
  for (const char* message : {"CollisionEvent", "Status"}) {
    const momenta::dbc::Signal* reaction = db.find(message)->signal("reaction");
    CHECK_EQUAL(static_cast<std::size_t>(momenta::kStrategyCount), reaction->value_names.size());
    for (int k = 0; k < momenta::kStrategyCount; ++k) {
      STRCMP_EQUAL(momenta::to_string(static_cast<momenta::Strategy>(k)), reaction->value_names.at(k).c_str());
    }
  }
  const momenta::dbc::Message* ack = db.find("ConfigAck");
  CHECK_EQUAL(static_cast<std::size_t>(momenta::can::kMaxConfigResult) + 1u, ack->signal("result")->value_names.size());
  const momenta::dbc::Signal* parameter = ack->signal("parameter");
  CHECK_EQUAL(static_cast<std::size_t>(momenta::can::kConfigParameterCount), parameter->value_names.size());
  for (const auto& p : momenta::can::kConfigParameters) {
    STRCMP_EQUAL(p.name, parameter->value_names.at(static_cast<int>(p.id)).c_str());
  }
  const momenta::dbc::Signal* mode = db.find("Status")->signal("mode");
  CHECK_EQUAL(static_cast<std::size_t>(momenta::can::kMaxControllerMode) + 1u, mode->value_names.size());
}
